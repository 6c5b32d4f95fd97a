"""bench ties: teaching by the hints in a room, and when ``enough taught`` is said."""

from bumper_mdp.bench.ties import enough, Step, taught
from bumper_mdp.io.resources import config_dir


def step(strategy, confidence=0.0, near=0.0):
    return Step(strategy, confidence, near, ())


def test_enough_taught_is_said_from_where_it_holds_to_the_end_of_one_strategy():
    a, b = (0, 0), (1, 0)
    run = [step(a, near=0.99), step(b, near=0.4), step(a, near=0.96), step(a, 0.97, 0.99)]
    assert enough(run, near=True) == 3  # said from presentation 3 on, of (1,1)
    assert enough(run, near=False) == 4  # the optimum's confidence: only the last
    assert enough(run[:2], near=True) is None  # not said at the end: never
    # said to the end, but of another strategy before: from where it is of the last one
    assert enough([step(b, near=0.99), step(a, near=0.99)], near=True) == 2


def test_a_taught_session_follows_the_hints_and_names_valid_strategies():
    steps = taught((str(config_dir() / 'rooms' / 'square.yaml'), 3, 3, True))
    assert len(steps) == 3
    for s in steps:
        assert all(k in (0, 1) for k in s.strategy) and len(s.strategy) == 2
        assert 0.0 <= s.confidence <= 1.0 and 0.0 <= s.near_confidence <= 1.0
        assert s.strategy not in s.ties

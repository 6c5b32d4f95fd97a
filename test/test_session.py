"""A learning session (``mdp.session``): what becomes of each presentation offered."""

import dataclasses

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.mdp.session import LearningSession


@pytest.fixture
def stream(table1):
    """Eight presentations of Table 1, unnamed; ``named(i, index)`` names one."""
    ps = simulate(table1, 8, 30, np.random.default_rng(3), with_step_payoffs=True)

    def named(i, index, source='s#1'):
        return dataclasses.replace(ps[i], source=(source, index))
    return ps, named


def test_each_presentation_is_learned_once_and_a_repeat_is_dropped(stream):
    ps, named = stream
    s = LearningSession(2, 2)
    assert s.offer(named(0, 0)).kind == 'learned'
    journalled = []
    out = s.offer(named(0, 0), before_learning=lambda: journalled.append(1))
    assert out.kind == 'repeat' and not journalled  # a repeat is not journalled again
    assert s.est.presentations == 1 and s.counts['repeats'] == 1
    # the same index of another source (a restarted recorder's run) is new
    assert s.offer(named(1, 0, 's#2'), lambda: journalled.append(1)).kind == 'learned'
    assert journalled == [1] and s.est.presentations == 2
    # unnamed presentations are never repeats (a file of the paper's kind)
    assert s.offer(ps[2]).kind == 'learned' and s.offer(ps[2]).kind == 'learned'


def test_a_gap_is_counted_and_filled_out_of_order(stream):
    _, named = stream
    s = LearningSession(2, 2)
    s.offer(named(0, 0))
    gap = s.offer(named(1, 3))
    assert gap.kind == 'learned' and gap.skipped == 2 and not gap.out_of_order
    assert s.counts['gaps'] == 1 and s.missing == 2
    late = s.offer(named(2, 1))
    assert late.kind == 'learned' and late.out_of_order and late.skipped == 0
    assert s.counts['out_of_order'] == 1 and s.missing == 1


def test_a_restarted_recorder_s_run_going_on_with_the_session_is_no_gap(stream):
    """After restarts, ``missing: 918`` and 5 gaps were said with every one learned."""
    _, named = stream
    s = LearningSession(2, 2)
    for run, indices in (('s#a', range(0, 3)), ('s#b', range(3, 6)), ('s#c', range(6, 8))):
        for n, index in enumerate(indices):
            assert s.offer(named(n, index, run)).skipped == 0
    assert s.missing == 0 and s.counts['gaps'] == 0
    assert set(s.missing_per_source().values()) == {0}
    # a run that does skip some of its session's indices still says so
    assert s.offer(named(0, 10, 's#d')).skipped == 2
    assert s.missing == 2 and s.missing_per_source()['s#d'] == 2
    assert s.offer(named(1, 4, 't#x')).skipped == 4  # a session's first run from 0


def test_a_refused_one_changes_nothing_but_the_count_and_names_the_field(stream):
    ps, named = stream
    s = LearningSession(2, 2)
    s.offer(named(0, 0))
    before = s.est.to_dict()
    bad = dataclasses.replace(named(1, 1), payoff=float('inf'))
    out = s.offer(bad)
    assert out.kind == 'refused' and 'payoff' in out.why
    assert s.counts['refused'] == 1 and s.est.to_dict() == before
    wrong = dataclasses.replace(named(2, 2), states=ps[2].states[:-1])
    out = s.offer(wrong)
    assert out.kind == 'refused' and 'states' in out.why and s.est.to_dict() == before


def test_ignore_learns_the_totals_alone_and_use_learns_the_steps(stream):
    ps, _ = stream
    assert ps[0].step_payoffs is not None
    use, ignore = LearningSession(2, 2), LearningSession(2, 2, 'ignore')
    for p in ps:
        use.offer(p)
        ignore.offer(p)
    assert ignore.est.step_observations == 0 and ignore.est.total_observations == len(ps)
    assert use.est.step_observations == sum(len(p.decisions) for p in ps)
    with pytest.raises(InputError, match='step_payoffs'):
        LearningSession(2, 2, 'sometimes')


def test_a_session_round_trips_and_a_replay_after_it_drops_what_it_holds(stream):
    _, named = stream
    s = LearningSession(2, 2)
    for i in range(4):
        s.offer(named(i, i))
    again = LearningSession.from_dict(s.to_dict(), 2, 2)
    assert again.to_dict() == s.to_dict()
    assert again.offer(named(3, 3)).kind == 'repeat'
    assert again.offer(named(4, 4)).kind == 'learned'
    with pytest.raises(InputError, match='estimator.m'):
        LearningSession.from_dict(s.to_dict(), 3, 2)
    forged = s.to_dict()
    forged['seen'] = {'s#1': [[0, 100]]}  # more seen than ever taken
    with pytest.raises(InputError, match='seen'):
        LearningSession.from_dict(forged, 2, 2)

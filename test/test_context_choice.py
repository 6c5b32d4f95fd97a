"""Choosing a context on held-out steps: the states that carry what happens next win."""

import math

import numpy as np

from bumper_mdp.mdp.context import Observation
from bumper_mdp.robot.context_choice import chosen, score_contexts
from bumper_mdp.robot.discovery import ReactionSpace

ZONES = ('left_bumper', 'right_bumper')
SPACE = ReactionSpace.from_list([-math.pi / 2, math.pi / 2, math.pi])


def runs(leg_matters, seed=1, count=40, per=8):
    """Random turns; turning around pays after a long leg only if ``leg_matters``."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        obs = [Observation(int(rng.integers(2)), float(rng.uniform(0, 4)), 0)]
        turns, ys = [], []
        for _ in range(per):
            a = SPACE.angles[rng.integers(len(SPACE))]
            long_leg = obs[-1].leg >= 2.0
            worth = 1.0 + (2.0 if a == math.pi and long_leg else 0.0) if leg_matters \
                else 1.0 + (1.0 if a == math.pi else 0.0)
            y = max(0.0, worth + rng.normal(0, 0.3))
            turns.append(a)
            ys.append(y)
            obs.append(Observation(int(rng.integers(2)), y, obs[-1].zone))
        out.append((obs, turns, ys))
    return out


def test_the_leg_is_chosen_where_the_payoff_depends_on_it_and_not_where_it_does_not():
    kinds = ['none', 'short_leg', 'previous_zone']
    where = score_contexts(runs(True), ZONES, SPACE, kinds)
    assert where[0].context == 'short_leg' and where[0].payoff > where[-1].payoff
    assert where[0].steps == 40 * 8 and chosen(where).startswith('short_leg (4 states)')
    nowhere = score_contexts(runs(False), ZONES, SPACE, kinds)
    assert nowhere[0].context == 'none'  # more states fit noise, and lose on held-out steps
    assert all(s.total == s.next_zone + s.payoff for s in nowhere)

"""The Markov world without ROS: it follows the chain and waits for each reaction."""

import math

import numpy as np
import pytest

from bumper_mdp.sim.markov_world import MarkovWorld


def test_markov_world_follows_the_chain(table1):
    rng = np.random.default_rng(4)
    w = MarkovWorld(table1, [math.pi / 2, -math.pi / 2], rng)
    steps, bumped = [], None
    for _ in range(200000):
        if bumped is None:
            bumped = w.step(0.3, 0.0, 0.05)
            if bumped is not None:
                turn = 0
            continue
        if turn < 10:  # react: turn ~ +90 deg (decision 1) in 10 steps
            w.step(0.0, math.pi / 2 / 0.5, 0.05)
            turn += 1
            continue
        x0, y0 = w.x, w.y
        nxt = w.step(0.3, 0.0, 0.05)
        i, k, j, payoff = w.last_step
        assert table1.states[i] == bumped and k == 0
        # the payoff R[k, i, j] shows up as forward travel, in one step that ends at
        # the next bump, in state j
        assert math.hypot(w.x - x0, w.y - y0) == pytest.approx(payoff)
        assert payoff == table1.R[k, i, j] and nxt == table1.states[j] and w.in_contact
        steps.append((i, j))
        bumped, turn = nxt, 0
        if len(steps) == 3000:
            break
    # empirical P[k=1, i=1, j=1] against Table 1's 0.05
    from_1 = [j for i, j in steps if i == 0]
    assert np.mean(np.array(from_1) == 0) == pytest.approx(0.05, abs=0.03)
    from_2 = [j for i, j in steps if i == 1]
    assert np.mean(np.array(from_2) == 0) == pytest.approx(0.19, abs=0.04)


def test_markov_world_ignores_forward_pushes_before_the_reaction(table1):
    w = MarkovWorld(table1, [1.0, -1.0], np.random.default_rng(0))
    while w.step(0.3, 0.0, 0.05) is None:
        pass
    for _ in range(5):  # an executor that has not seen the bump yet keeps pushing
        assert w.step(0.3, 0.0, 0.05) is None
    assert w.in_contact and w.last_step is None


def test_markov_world_reaction_shorter_than_a_step_does_not_deadlock(table1):
    # back-up and turn commands both arrive between two steps; only forward is sampled
    w = MarkovWorld(table1, [1.0, -1.0], np.random.default_rng(0))
    while w.step(0.3, 0.0, 0.05) is None:
        pass
    w.command(-0.2, 0.0)
    w.command(0.0, 4.0)
    w.command(0.3, 0.0)
    assert w.step(0.3, 0.0, 0.05) is not None  # the leg, and at its end the next bump
    assert w.in_contact and w.last_step is not None

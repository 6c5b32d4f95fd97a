"""
The learner in closed loop: after some teaching, the learner's choice runs each presentation.

What runs in presentation q (0-based): a random pure strategy while ``q < teach``;
then what ``exploration`` chooses, as the learner node chooses it
(:mod:`bumper_mdp.mdp.exploration`: ``none``, ``thompson`` or ``epsilon``), and held
back as the node holds it back (``held_back``: the estimates' optimum only once it is
identifiable): while held back, what ran last runs on, as the executor keeps what it
has.

The learner learns from every presentation, its own included. Regret sums, over the
presentations, the true optimum's ``V`` minus ``V`` of the strategy run, with the
model that is true at that presentation (``drift_model`` from ``drift_at`` on).
"""

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.direct import (
    BRUTE_FORCE_LIMIT, brute_force, mean_payoff, solve)
from bumper_mdp.mdp.exploration import explore, EXPLORATION, held_back, THOMPSON_SCALE
from bumper_mdp.mdp.inverse import DEFAULT_GATE
from bumper_mdp.mdp.model import ControlledMarkovChain
from bumper_mdp.mdp.operator import random_strategy, simulate
from bumper_mdp.mdp.session import LearningSession
from bumper_mdp.io.presentations import Presentation
from bumper_mdp.robot.discovery import ReactionSpace

#: A pure strategy: a 0-based decision per state.
Strategy = Tuple[int, ...]


@dataclass
class ClosedLoop:
    """What ran, what was best, and the regret of a closed-loop run (0-based)."""

    strategies: List[Strategy]    # the strategy run in each presentation
    true_optimum: List[Strategy]  # the true optimum at each presentation
    optimal: List[bool]           # whether they were the same
    regret: float        # sum of V* - V^run over the presentations


def closed_loop(model: ControlledMarkovChain, presentations: int, steps: int, teach: int,
                exploration: str, rng: np.random.Generator, epsilon: float = 0.1,
                forgetting: float = 1.0, drift_model: Optional[ControlledMarkovChain] = None,
                drift_at: Optional[int] = None, regressor: str = 'auto',
                thompson_scale: float = THOMPSON_SCALE, gate: float = DEFAULT_GATE,
                method: str = 'policy-iteration', step_noise: float = 0.0,
                step_payoffs: str = 'ignore', restart_at: Optional[int] = None) -> ClosedLoop:
    """
    Run the loop; returns a :class:`ClosedLoop` (see the module docstring).

    ``gate``: the estimator's plausibility gate, which is also its change detector
    (the learner's ``outlier_gate``); 0 turns both off, as in the paper. ``method``:
    how the learner solves the direct problem (``brute`` or ``policy-iteration``).
    ``step_noise``: sd of the noise on each step's payoff; ``step_payoffs``: ``use``
    gives the learner each step's payoff, ``ignore`` only the totals. ``restart_at``:
    the learner starts afresh at this presentation (0-based): an oracle that knows
    when the world changed.
    """
    if exploration not in EXPLORATION:
        raise InputError('exploration', exploration, f'must be one of {list(EXPLORATION)}')
    if not 0.0 < thompson_scale <= 1.0:
        raise InputError('thompson_scale', thompson_scale, 'must be in (0, 1]')
    if not 0 <= teach <= presentations:
        raise InputError('teach', teach, f'must be in 0..{presentations}')
    if not 0.0 <= epsilon <= 1.0:
        raise InputError('epsilon', epsilon, 'must be in [0, 1]')
    if not gate >= 0.0:
        raise InputError('outlier_gate', gate, 'must be >= 0 (0: no change detector)')

    def fresh() -> LearningSession:
        return LearningSession(model.m, model.K, step_payoffs, regressor=regressor,
                               forgetting=forgetting, gate=gate)

    session, taken = fresh(), [0]
    run: List[Strategy] = []

    def choose(done: List[Presentation]) -> Strategy:
        nonlocal session
        for q, p in enumerate(done[taken[0]:], taken[0]):
            if q == restart_at:
                session = fresh()
            session.offer(p)
        taken[0] = len(done)
        est = session.est
        if len(done) < teach or est.presentations == 0:
            f = random_strategy(rng, model.m, model.K)
        elif held_back(est, exploration) is not None:
            f = run[-1] if run else random_strategy(rng, model.m, model.K)
        else:
            f = explore(est, exploration, rng, epsilon, method,
                        thompson_scale=thompson_scale)
        run.append(f)
        return f

    simulate(model, presentations, steps, rng, drift_model=drift_model, drift_at=drift_at,
             teacher=choose, step_noise=step_noise,
             with_step_payoffs=step_payoffs == 'use')
    return score(model, run, drift_model, drift_at)


def score(model: ControlledMarkovChain, run: List[Strategy],
          drift_model: Optional[ControlledMarkovChain] = None,
          drift_at: Optional[int] = None) -> ClosedLoop:
    """Return the :class:`ClosedLoop` of the strategies ``run``, one per presentation."""
    # the truth by brute force where it can be enumerated, else by policy iteration
    best = {id(m): brute_force(m.P, m.r) if m.K ** m.m <= BRUTE_FORCE_LIMIT else
            solve(m.P, m.r, 'policy-iteration') for m in (model, drift_model) if m is not None}
    truths = [drift_model if drift_model is not None and drift_at is not None and
              q >= drift_at else model
              for q in range(len(run))]
    optimum = [tuple(int(k) for k in best[id(t)].strategy) for t in truths]
    regret = sum(best[id(t)].mean_payoff - mean_payoff(t, np.asarray(f))
                 for t, f in zip(truths, run))
    return ClosedLoop(run, optimum, [f == o for f, o in zip(run, optimum)], float(regret))


@dataclass
class DiscoveryLoop:
    """What a closed loop with reaction discovery ran, against the best it could run."""

    angles: List[Tuple[float, ...]]  # the turn per state run in each presentation (rad)
    values: List[float]              # the mean payoff per step of each
    oracle: Tuple[float, ...]        # the best candidate turns per state
    oracle_value: float
    shown_value: float  # the best of the strategies over the decisions shown
    regret: float       # sum over presentations of oracle_value - value
    trial_share: float  # share of the steps that were trials


def discovery_loop(model: ControlledMarkovChain, presentations: int, steps: int, teach: int,
                   rng: np.random.Generator, space: ReactionSpace,
                   shown: Sequence[int] = (0, 1), max_trial_share: float = 0.2,
                   step_noise: float = 0.0) -> DiscoveryLoop:
    """
    Teach with the decisions ``shown`` for ``teach`` presentations, then discover.

    ``model``'s decisions have turns (:class:`~bumper_mdp.robot.discovery.AngleFamily`):
    every step of a presentation is learned at the turn run, with its payoff (and a
    normal noise of sd ``step_noise``); after the teaching, each presentation runs
    what :class:`~bumper_mdp.robot.discovery.Discovery` chooses from ``space``.
    """
    from bumper_mdp.mdp.direct import all_strategies, policy_iteration
    from bumper_mdp.robot.discovery import AngleFamily, Discovery
    family = AngleFamily(model)  # InputError unless each decision has its turn
    decision_turns = model.turn_angles
    assert decision_turns is not None
    for n, k in enumerate(shown):
        if not 0 <= k < model.K:
            raise InputError(f'shown[{n}]', k + 1, f'must be a decision in 1..{model.K}')
    if not 0 <= teach <= presentations:
        raise InputError('teach', teach, f'must be in 0..{presentations}')
    P, r = family.chain(space.angles)
    best = tuple(int(c) for c in policy_iteration(P, r).strategy)
    oracle = tuple(space.angles[c] for c in best)
    oracle_value = family.value(oracle)
    shown_value = max(family.value([decision_turns[shown[k]] for k in f])
                      for f in all_strategies(model.m, len(shown)))
    d = Discovery(model.m, space, max_trial_share)
    start = model.start if model.start is not None else np.full(model.m, 1.0 / model.m)
    state = int(rng.choice(model.m, p=start))
    run: List[Tuple[float, ...]] = []
    values: List[float] = []
    for q in range(presentations):
        trial = None
        if q < teach or d.incumbent() is None:
            angles = tuple(decision_turns[shown[int(rng.integers(len(shown)))]]
                           for _ in range(model.m))
        else:
            f, trial = d.choose(rng, steps)
            assert f is not None  # there is an incumbent
            angles = d.angles(f)
        states: List[int] = [state]
        turns: List[float] = []
        ys: List[Optional[float]] = []
        for _ in range(steps):
            p_row, r_row = family.at(angles[state], state)
            nxt = int(rng.choice(model.m, p=p_row))
            ys.append(float(r_row[nxt] + rng.normal(0.0, step_noise)) if step_noise
                      else float(r_row[nxt]))
            turns.append(angles[state])
            states.append(nxt)
            state = nxt
        d.learn(states, turns, ys, trial, strategy=[space.nearest(a) for a in angles])
        run.append(angles)
        values.append(family.value(angles))
    regret = float(sum(oracle_value - v for v in values))
    return DiscoveryLoop(run, values, oracle, oracle_value, shown_value, regret,
                         d.trial_bumps / max(d.bumps, 1))

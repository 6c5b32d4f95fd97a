"""
Teaching with the learner's hints.

A simulated operator that demonstrates, in each presentation, what the learner
suggests after the presentations before it.
"""

from typing import Any, List, Optional, Tuple, TYPE_CHECKING

import numpy as np

from bumper_mdp.io.presentations import Presentation
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.mdp.posterior import Belief, belief, belief_rng, Strategy
from bumper_mdp.mdp.session import LearningSession

if TYPE_CHECKING:
    from bumper_mdp.mdp.model import ControlledMarkovChain

TEACHING = ('random', 'hints')


class SimulatedLearner:
    """A learning session fed presentations as they come, keeping its belief after each."""

    def __init__(self, m: int, K: int, seed: int = 0, step_payoffs: str = 'use',
                 rule_out: bool = True, **estimator: Any) -> None:
        self.session = LearningSession(m, K, step_payoffs, **estimator)
        self.seed, self.rule_out = seed, rule_out
        self.beliefs: List[Optional[Belief]] = []  # the Belief after each presentation

    @property
    def est(self) -> OnlineEstimator:
        """Return the session's estimator."""
        return self.session.est

    def take(self, done: List[Presentation]) -> Optional[Belief]:
        """Learn the presentations of ``done`` not yet learned; return the last Belief."""
        for p in done[len(self.beliefs):]:
            self.session.offer(p)
            self.beliefs.append(belief(self.est, belief_rng(self.seed, self.est),
                                       rule_out=self.rule_out))
        return self.beliefs[-1] if self.beliefs else None

    def hint(self, done: List[Presentation]) -> Optional[Strategy]:
        """Return the strategy to demonstrate next (None before anything was learned)."""
        b = self.take(done)
        return b.next_demonstration if b is not None else None


def teach(model: 'ControlledMarkovChain', presentations: int, steps: int,
          rng: np.random.Generator, teaching: str = 'random', seed: int = 0,
          step_payoffs: str = 'use',
          **simulate_kwargs: Any) -> Tuple[List[Presentation], SimulatedLearner]:
    """
    Simulate teaching by ``teaching``; returns ``(presentations, learner)``.

    ``step_payoffs``: how the learner treats the steps' payoffs, where the
    presentations have them (``with_step_payoffs=True`` of ``simulate_kwargs``).
    """
    from bumper_mdp.mdp.operator import simulate
    learner = SimulatedLearner(model.m, model.K, seed, step_payoffs)
    ps = simulate(model, presentations, steps, rng,
                  teacher=learner.hint if teaching == 'hints' else None, **simulate_kwargs)
    learner.take(ps)
    return ps, learner

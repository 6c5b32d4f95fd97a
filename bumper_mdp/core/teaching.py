"""
Teaching with the learner's hints.

A simulated operator that demonstrates, in each presentation, what the learner
suggests after the presentations before it.
"""

from bumper_mdp.core.inverse import OnlineEstimator
from bumper_mdp.core.posterior import belief, belief_rng

TEACHING = ('random', 'hints')


class Learner:
    """An estimator that takes presentations as they come and keeps its beliefs."""

    def __init__(self, m, K, seed=0, **estimator):
        self.est = OnlineEstimator(m, K, **estimator)
        self.seed = seed
        self.beliefs = []   # the Belief after each presentation

    def take(self, done):
        """Learn the presentations of ``done`` not yet learned; return the last Belief."""
        for p in done[len(self.beliefs):]:
            self.est.update(p)
            self.beliefs.append(belief(self.est, belief_rng(self.seed, self.est)))
        return self.beliefs[-1] if self.beliefs else None

    def hint(self, done):
        """Return the strategy to demonstrate next (None before anything was learned)."""
        b = self.take(done)
        return b.next_demonstration if b is not None else None


def teach(model, presentations, steps, rng, teaching='random', seed=0, **simulate_kwargs):
    """Simulate teaching by ``teaching``; returns ``(presentations, learner)``."""
    from bumper_mdp.core.operator import simulate
    learner = Learner(model.m, model.K, seed)
    ps = simulate(model, presentations, steps, rng,
                  teacher=learner.hint if teaching == 'hints' else None, **simulate_kwargs)
    learner.take(ps)
    return ps, learner

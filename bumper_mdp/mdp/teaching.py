"""
Teaching with the learner's hints.

A simulated operator that demonstrates, in each presentation, what the learner
suggests after the presentations before it.
"""

from bumper_mdp.mdp.posterior import belief, belief_rng
from bumper_mdp.mdp.session import LearningSession

TEACHING = ('random', 'hints')


class SimulatedLearner:
    """A learning session fed presentations as they come, keeping its belief after each."""

    def __init__(self, m, K, seed=0, step_payoffs='use', **estimator):
        self.session = LearningSession(m, K, step_payoffs, **estimator)
        self.seed = seed
        self.beliefs = []   # the Belief after each presentation

    @property
    def est(self):
        """Return the session's estimator."""
        return self.session.est

    def take(self, done):
        """Learn the presentations of ``done`` not yet learned; return the last Belief."""
        for p in done[len(self.beliefs):]:
            self.session.offer(p)
            self.beliefs.append(belief(self.est, belief_rng(self.seed, self.est)))
        return self.beliefs[-1] if self.beliefs else None

    def hint(self, done):
        """Return the strategy to demonstrate next (None before anything was learned)."""
        b = self.take(done)
        return b.next_demonstration if b is not None else None


def teach(model, presentations, steps, rng, teaching='random', seed=0, step_payoffs='use',
          **simulate_kwargs):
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

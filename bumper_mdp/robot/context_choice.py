"""
Choosing a context on the data: which states make the chain most predictive (no ROS).

A context is worth its states if the chain over them predicts what happens next
better than a coarser one does, on steps it did not learn from. Each context's model
(:class:`~bumper_mdp.robot.discovery.Discovery` over its states, the contexts of a
zone sharing one process) is fitted on half of the presentations and scored on the
other half, then the halves swap:

* **the next zone**: the mean log-likelihood of the zone of the next bump, the chain's
  transition to any state of that zone;
* **the payoff**: the mean Gaussian log-likelihood of each step's payoff, the
  posterior mean of its (state, turn) with the posterior's spread and the steps' own.

The two are in one unit (nats per step), so their sum ranks the contexts: states that
fit noise lose on held-out steps, states that carry what the zone alone misses win.
The score compares the states; whether the chain over the best of them values whole
strategies right is what the on-policy records are for.
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

from bumper_mdp.mdp.context import ContextStates, Observation
from bumper_mdp.robot.discovery import Discovery, ReactionSpace

#: One presentation as observed: the observation at each bump (one more than the
#: steps), each step's turn (rad) and its payoff (None: not measured).
ObservedRun = Tuple[Sequence[Observation], Sequence[float], Sequence[Optional[float]]]


@dataclass(frozen=True)
class ContextScore:
    """How well a context's chain predicts held-out steps (nats per step, higher is better)."""

    context: str
    states: int
    next_zone: float   # mean log-likelihood of the next bump's zone
    payoff: float      # mean log-likelihood of the step's payoff
    steps: int         # held-out steps scored

    @property
    def total(self) -> float:
        """Return the two log-likelihoods summed: what the contexts are ranked by."""
        return self.next_zone + self.payoff


def score_contexts(runs: Sequence[ObservedRun], zones: Sequence[str], space: ReactionSpace,
                   contexts: Sequence[str]) -> List[ContextScore]:
    """Score each context on ``runs`` by two-fold cross-validation; best first."""
    out = []
    for name in contexts:
        states = ContextStates.of(zones, name)
        next_zone = payoff = 0.0
        scored = 0
        for held in (0, 1):
            d = Discovery(states.m, space, 0.0, zones=states.zones_of_states, records=False)
            for q, (obs, turns, ys) in enumerate(runs):
                if q % 2 != held:
                    d.learn([states.state(o) for o in obs], turns, ys)
            P, noise = d.transitions(), d.noise()
            posts = [d.posterior(i) for i in range(states.m)]
            for q, (obs, turns, ys) in enumerate(runs):
                if q % 2 != held:
                    continue
                for n, (a, y) in enumerate(zip(turns, ys)):
                    c = space.candidate(a)
                    if c is None or y is None:
                        continue
                    i = states.state(obs[n])
                    nxt = obs[n + 1].zone
                    p = float(sum(P[c, i, j] for j in range(states.m)
                                  if states.zone(j) == nxt))
                    next_zone += math.log(max(p, 1e-12))
                    var = float(posts[i].cov[c, c]) + noise
                    payoff += -0.5 * (math.log(2 * math.pi * var)
                                      + (y - float(posts[i].mean[c])) ** 2 / var)
                    scored += 1
        k = max(scored, 1)
        out.append(ContextScore(name, states.m, next_zone / k, payoff / k, scored))
    return sorted(out, key=lambda s: -s.total)


def chosen(scores: Sequence[ContextScore]) -> str:
    """Return the context the scores pick, with why, for people."""
    best = scores[0]
    rest = ', '.join(f'{s.context} {s.total:+.3f}' for s in scores[1:])
    return (f'{best.context} ({best.states} states): {best.total:+.3f} nats per held-out '
            f'step (next zone {best.next_zone:+.3f}, payoff {best.payoff:+.3f}), against '
            f'{rest}')

"""
What the learner runs next, from what it knows (0-based strategies).

* ``none``: the optimum of the point estimates (certainty equivalence, the paper's rule);
* ``thompson``: the optimum of one sample of the posterior (:mod:`bumper_mdp.mdp.posterior`)
  tempered by ``thompson_scale`` (:data:`THOMPSON_SCALE`);
* ``epsilon``: a random pure strategy with probability ``epsilon``, else as ``none``.
"""

from typing import Optional, Tuple, TYPE_CHECKING

import numpy as np

from bumper_mdp.mdp.direct import policy_iteration_many
from bumper_mdp.mdp.operator import random_strategy
from bumper_mdp.mdp.posterior import sample

if TYPE_CHECKING:
    from bumper_mdp.mdp.inverse import OnlineEstimator

#: A pure strategy: a 0-based decision per state.
Strategy = Tuple[int, ...]

EXPLORATION = ('none', 'thompson', 'epsilon')
#: What the learner runs by default: tempered Thompson sampling, the lowest regret of
#: the rules in bench adaptive (docs/benchmarks.md).
DEFAULT_EXPLORATION = 'thompson'
#: Thompson sampling's spread, a share of the posterior's (``posterior.sample``): the
#: posterior itself explores too long; this share was the best (docs/benchmarks.md).
THOMPSON_SCALE = 0.4


def held_back(est: 'OnlineEstimator', exploration: str, require_identifiable: bool = True,
              confident: Optional[bool] = None) -> Optional[str]:
    """
    Return why no strategy may be run from ``est`` yet, or None if one may.

    With nothing learned there is nothing to run. It must be confident enough, where
    that is asked (``confident``: whether the belief reached its threshold; None: not
    asked). Running the estimates' optimum (``none``) it must be identifiable, unless
    ``require_identifiable`` is off; while it explores it need not: running what it is
    unsure of is how it gets sure. The learner node and
    :func:`bumper_mdp.sim.closed_loop.closed_loop` both hold back by it; what ran
    before runs on.
    """
    if not est.presentations:
        return 'nothing learned yet'
    if confident is False:
        return 'not confident enough yet'
    if exploration == 'none' and require_identifiable and not est.identifiable():
        return 'no identifiable strategy yet'
    return None


def explore(est: 'OnlineEstimator', exploration: str, rng: np.random.Generator,
            epsilon: float = 0.1, method: str = 'policy-iteration',
            best: Optional[Strategy] = None,
            thompson_scale: float = THOMPSON_SCALE) -> Strategy:
    """
    Return the strategy to run next by ``exploration`` (0-based), from what ``est`` knows.

    ``best``: the optimum of the point estimates, if already solved. The learner node
    and :func:`bumper_mdp.sim.closed_loop.closed_loop` both choose with it.
    """
    if best is None:
        best = tuple(int(k) for k in est.solve(method).strategy)
    if exploration == 'thompson':
        P, r = sample(est, 1, rng, thompson_scale)
        return tuple(int(k) for k in policy_iteration_many(P, r, best)[0])
    if exploration == 'epsilon' and rng.random() < epsilon:
        return random_strategy(rng, est.m, est.K)
    return best

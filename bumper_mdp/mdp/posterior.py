"""
What the learner knows: a posterior over (P, payoffs), and what to teach next.

From what the estimator keeps: each row ``P[k, i, :]`` is Dirichlet with the
(forgetting-weighted) transition counts plus the prior's pseudo-counts; the RLS
unknowns are normal, ``N(theta, s2 C)``, with the noise variance ``s2`` estimated from
the innovations (never counted as less than ``POSTERIOR_NOISE_FLOOR`` of the mean
|payoff|), under a prior of the payoffs' own scale (:func:`payoff_posterior`). Samples
of both give, per sample, every strategy's mean payoff ``V`` (by
``mdp.direct.policy_iteration_many`` on all samples at once): the probability that a
strategy is the optimum is the share of samples whose optimum it is, and a credible
interval of its ``V`` the quantiles of its ``V`` over the samples.

Good enough: where strategies are near-ties (three within 2% of each other in the
square room), the probability of being *the* optimum is a coin toss that no amount of
teaching settles. The belief also holds the probability that a strategy's ``V`` is
within ``tolerance`` (a share of the optimum's ``|V|``) of the sample's optimum, for
the point estimate (``near_confidence``) and for the most probable optima
(``near``); those at least ``TIE`` likely to be within tolerance are its ties.

What to teach next (:func:`next_demonstration`): while a (state, decision) pair was
never seen, a strategy that shows the unseen ones; then, between the most probable
optimum (the leader) and the next most probable (the challenger), the one whose
decisions where they differ were shown less. It teaches exactly what could change the
answer, and it is measured against random teaching in ``bench teaching``. A strategy
already shown and ruled out (less than ``RULED_OUT`` likely within tolerance) is never
asked for again: the most probable optimum that is not ruled out is.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, TYPE_CHECKING

import numpy as np

from bumper_mdp.mdp.direct import evaluate_many, policy_iteration_many

if TYPE_CHECKING:
    from bumper_mdp.mdp.inverse import OnlineEstimator

#: A pure strategy: a 0-based decision per state.
Strategy = Tuple[int, ...]


#: Posterior samples per belief: the probability of the optimum is a share of them.
SAMPLES = 400
#: Credible level of the interval of V.
LEVEL = 0.90
#: The posterior counts the payoff noise as no less than this share of the mean
#: |payoff|. Smaller than the gate's (``inverse.GATE_NOISE_FLOOR``, which guards
#: against a hair trigger): the larger one cost teaching for no gain in calibration
#: (docs/benchmarks.md).
POSTERIOR_NOISE_FLOOR = 0.001
#: The noise's prior guess: sd this share of the mean |payoff|, worth this many
#: innovations (:func:`noise_variance`).
NOISE_PRIOR = 0.2
NOISE_PRIOR_WEIGHT = 1.0
#: Innovations of the paper regressor's fit before its variance bounds the noise.
BOUND_WARMUP = 3
#: Within how much of the optimum's |V| a strategy counts as good enough (a share).
TOLERANCE = 0.05
#: The most probable optima whose chance to be within tolerance is computed.
CANDIDATES = 8
#: A strategy at least this likely to be within tolerance of the optimum ties with it.
TIE = 0.5
#: A strategy shown in full that is less likely than this to be within tolerance is
#: ruled out: never taught again.
RULED_OUT = 0.05


@dataclass(frozen=True)
class Belief:
    """What the learner believes after some presentations (strategies 0-based)."""

    strategy: Strategy            # optimum of the point estimates: what it would publish
    confidence: float             # posterior probability that ``strategy`` is the optimum
    interval: Tuple[float, float]  # (lo, hi) LEVEL credible interval of V of ``strategy``
    next_demonstration: Strategy  # the strategy to teach next
    leader: Strategy              # the most probable optimum
    prob_optimal: Dict[Strategy, float]  # strategy -> probability of being the optimum
    #: Posterior probability that ``strategy``'s V is within ``tolerance`` of the optimum.
    near_confidence: float = 0.0
    #: strategy -> probability of being within ``tolerance`` of the optimum, for
    #: ``strategy``, the hint and the ``CANDIDATES`` most probable optima.
    near: Dict[Strategy, float] = field(default_factory=dict)
    tolerance: float = TOLERANCE

    @property
    def ties(self) -> Tuple[Strategy, ...]:
        """Return the strategies other than ``strategy`` that tie with it, likeliest first."""
        return tuple(f for f in sorted(self.near, key=lambda f: -self.near[f])
                     if f != self.strategy and self.near[f] >= TIE)


def sample(est: 'OnlineEstimator', n: int, rng: np.random.Generator,
           scale: float = 1.0) -> Tuple[np.ndarray, np.ndarray]:
    """
    ``(P, r)`` of ``n`` posterior samples: shapes (n, K, m, m) and (n, K, m).

    ``scale``: the samples' spread around the posterior mean as a share of the
    posterior's (1: the posterior itself). Below 1 it is a tempered posterior, as
    Thompson sampling uses it to explore less (Chapelle and Li, 2011): the normal's
    deviations are scaled by ``scale`` and the Dirichlet's counts by ``1 / scale**2``,
    which scales the sd of a well-counted row by ``scale`` too.
    """
    m, K = est.m, est.K
    alpha = (est.counts + est.prior / m) / scale ** 2
    P = rng.gamma(np.broadcast_to(alpha, (n, K, m, m)))
    P /= P.sum(axis=3, keepdims=True)
    mean, root = est.payoff_moments()
    theta = mean + scale * rng.standard_normal((n, est.rls.n)) @ root.T
    if est.nonnegative:  # a path or an area: the posterior is truncated at 0
        np.maximum(theta, 0.0, out=theta)
    if est.regressor == 'transitions':
        r = np.einsum('skij,skij->ski', P, theta.reshape(n, K, m, m))
    else:
        r = theta.reshape(n, K, m)
    return P, r


def noise_variance(est: 'OnlineEstimator') -> float:
    """
    Return the noise variance of a presentation's payoff that the posterior assumes.

    The estimate from the innovations, pulled towards a prior guess worth
    ``NOISE_PRIOR_WEIGHT`` innovations: until predictions are informative (more
    presentations than the unknowns they touch) there are no innovations to estimate
    it from. The guess is sd ``NOISE_PRIOR`` of the mean |payoff|, or, once the paper
    regressor fitted beside the transitions one (``est.bound``) has ``BOUND_WARMUP``
    innovations, the smaller of that and its innovation variance, which bounds the
    noise from above (it also holds the spread of the transitions). The weight is
    the one calibrated in room sessions (docs/benchmarks.md).
    """
    prior = (NOISE_PRIOR * est.scale) ** 2
    if est.bound is not None and est.bound.s2_count >= BOUND_WARMUP:
        prior = min(prior, est.bound.s2)
    n = est.s2_count
    if n + NOISE_PRIOR_WEIGHT <= 0:
        return est.s2
    return (n * est.s2 + NOISE_PRIOR_WEIGHT * prior) / (n + NOISE_PRIOR_WEIGHT)


def payoff_posterior(est: 'OnlineEstimator',
                     floor: float = POSTERIOR_NOISE_FLOOR) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the mean and a square root of the covariance of the payoff unknowns.

    The RLS fit ``N(rls.theta, s2 C)`` carries its own prior, ``N(theta_0, s2 * 1e4)``:
    far too wide for an unknown no data has touched (sd 1,500 for a per-step payoff
    near 50 on Table 1), and with fewer presentations than unknowns ``rls.theta``
    extrapolates wildly (-0.7 m per step in the room). The posterior here combines
    the fit with a prior of the payoffs' own scale on each per-step payoff,
    ``N(mu, mu^2)`` with ``mu`` the mean payoff per step: precision
    ``(s2 C)^-1 + I / mu^2``, and the mean weighs the fit and ``mu`` by their
    precisions.
    """
    s2 = max(noise_variance(est), (floor * est.scale) ** 2)
    C = 0.5 * (est.rls.C + est.rls.C.T)
    w, V = np.linalg.eigh(C)
    mu = est.step_mean
    tau2 = max(abs(mu), 1e-9) ** 2
    with np.errstate(divide='ignore'):  # s2 = 0 (all payoffs 0): the data pin it exactly
        fit = 1.0 / (np.clip(w, 1e-300, None) * s2)
    var = 1.0 / (fit + 1.0 / tau2)
    fit = np.where(np.isfinite(fit), fit, 1e300)
    coef = var * (fit * (V.T @ est.rls.theta) + mu / tau2 * V.sum(axis=0))
    return V @ coef, V * np.sqrt(var)


def nonnegative_mean(mean: np.ndarray, root: np.ndarray) -> np.ndarray:
    """
    Project a normal's mean onto the payoffs >= 0, in the normal's own metric.

    The point ``theta >= 0`` nearest to ``mean`` in the Mahalanobis distance of the
    covariance ``root @ root.T`` (a bounded least-squares problem): where one
    unknown is pushed up to 0, the ones correlated with it move as the data say.
    """
    from scipy.optimize import lsq_linear
    U, sv, _ = np.linalg.svd(root, full_matrices=False)
    keep = sv > sv.max() * 1e-12
    A = (U[:, keep] / sv[keep]).T  # A.T @ A is the precision (on the covariance's range)
    res = lsq_linear(A, A @ mean, bounds=(0.0, np.inf),
                     method='bvls' if mean.size <= 256 else 'trf')
    return np.asarray(np.maximum(res.x, 0.0) if res.status >= 0 else np.maximum(mean, 0.0))


def gains(P: np.ndarray, r: np.ndarray, strategy: Strategy) -> np.ndarray:
    """Mean payoff ``V`` of one strategy in each sample: shape (n,)."""
    g, _ = evaluate_many(P, r, np.broadcast_to(np.asarray(strategy), (P.shape[0], P.shape[2])))
    return g


def next_demonstration(est: 'OnlineEstimator', best: np.ndarray, leader: Strategy,
                       near: Optional[Dict[Strategy, float]] = None) -> Strategy:
    """
    Return the strategy to teach next, from the samples' optima ``best`` (n, m).

    Per state: a decision never seen there first; else, of the two decisions most
    often optimal there across the samples (the leader's and its challenger), the one
    shown less so far. A state where every sample agrees gets the leader's decision.
    ``near`` (strategy -> probability of being within tolerance of the optimum): a
    hint so made that was shown in full and is ruled out gives way
    (:func:`give_way`).
    """
    hint = contender_hint(est, best, leader)
    return hint if near is None else give_way(est, hint, leader, near)


def contender_hint(est: 'OnlineEstimator', best: np.ndarray, leader: Strategy) -> Strategy:
    """Return :func:`next_demonstration`'s per-state rule alone: unseen, then contenders."""
    visits = est.visits  # (K, m)
    out = []
    for i in range(est.m):
        unseen = np.flatnonzero(visits[:, i] <= 0)
        if unseen.size:
            out.append(int(unseen[0]))
            continue
        votes = np.bincount(best[:, i], minlength=est.K)
        top = [int(k) for k in np.argsort(-votes, kind='stable')[:2] if votes[k] > 0]
        if len(top) < 2:
            out.append(int(leader[i]))
        else:
            out.append(min(top, key=lambda k: (visits[k, i], k != leader[i])))
    return tuple(out)


def give_way(est: 'OnlineEstimator', hint: Strategy, leader: Strategy,
             near: Dict[Strategy, float]) -> Strategy:
    """
    Return ``hint``, or, where it was shown in full and is ruled out, another.

    The other is the most probable optimum in ``near`` that is not ruled out, whose
    pairs apart from the leader's were shown least (the leader if none is left).
    """
    visits = est.visits
    if hint not in near or near[hint] >= RULED_OUT or \
            any(visits[k, i] <= 0 for i, k in enumerate(hint)):
        return hint
    alive = [f for f in near if near[f] >= RULED_OUT and f != leader]

    def shown(f: Strategy) -> float:
        apart = [visits[k, i] for i, k in enumerate(f) if k != leader[i]]
        return float(min(apart)) if apart else float('inf')
    return min(alive, key=lambda f: (shown(f), -near[f])) if alive else leader


def within(P: np.ndarray, r: np.ndarray, best: np.ndarray, strategies: List[Strategy],
           tolerance: float) -> Dict[Strategy, float]:
    """
    Return each strategy's probability of being within ``tolerance`` of the optimum.

    Per sample, its ``V`` against the ``V`` of that sample's optimum (``best``, (n, m)):
    within when short of it by no more than ``tolerance`` of the optimum's ``|V|``.
    """
    top, _ = evaluate_many(P, r, best)
    slack = top - tolerance * np.abs(top) - 1e-12 * np.maximum(1.0, np.abs(top))
    return {f: float(np.mean(gains(P, r, f) >= slack)) for f in strategies}


def belief_rng(seed: int, est: 'OnlineEstimator') -> np.random.Generator:
    """
    Return the generator of the samples after ``est.presentations`` presentations.

    The learner node, ``bumper-mdp learn`` and the simulated teaching all draw with it,
    so they hold the same beliefs after the same presentations.
    """
    return np.random.default_rng([seed, est.presentations])


def belief(est: 'OnlineEstimator', rng: np.random.Generator, samples: int = SAMPLES,
           method: str = 'policy-iteration', tolerance: float = TOLERANCE,
           rule_out: bool = True) -> Optional[Belief]:
    """
    Return the learner's :class:`Belief`, or None before its first presentation.

    ``rule_out``: the hint never asks again for a strategy shown and ruled out (False:
    the leader-or-challenger rule alone, the baseline ``bench teaching`` compares).
    """
    if est.presentations == 0:
        return None
    point = tuple(int(k) for k in est.solve(method).strategy)
    P, r = sample(est, samples, rng)
    best = policy_iteration_many(P, r, point)
    keys, counts = np.unique(best, axis=0, return_counts=True)
    prob = {tuple(int(k) for k in key): c / samples for key, c in zip(keys, counts)}
    leader = max(prob, key=lambda f: prob[f])
    lo, hi = np.quantile(gains(P, r, point), [(1 - LEVEL) / 2, (1 + LEVEL) / 2])
    hint = contender_hint(est, best, leader)
    likeliest = sorted(prob, key=lambda f: (-prob[f], f))[:CANDIDATES]
    near = within(P, r, best, list(dict.fromkeys([point, hint, *likeliest])), tolerance)
    if rule_out:
        hint = give_way(est, hint, leader, near)
    return Belief(point, float(prob.get(point, 0.0)), (float(lo), float(hi)), hint, leader,
                  prob, near[point], near, tolerance)

"""
Inverse problem: estimate P and the payoffs from the operator's presentations.

Stage 1: per presentation, decision frequencies per state and the closest pure
strategy. Stage 2: transition counts with a prior. Stage 3: recursive least squares
of each presentation's total payoff on its counts. See ``docs/method.md``.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, Iterable, List, Optional, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import MAX_STEP_PAYOFF, PAYOFFS, Presentation
from bumper_mdp.mdp.direct import solve, Solution
from bumper_mdp.mdp.rls import RecursiveLeastSquares

REGRESSORS = ('auto', 'transitions', 'paper')
DEFAULT_REGRESSOR = 'auto'
#: ``auto`` takes the transitions regressor up to this many unknowns (m*m*K), the
#: paper's above: the transitions covariance has (m*m*K)**2 entries (1.25 GB and
#: seconds per update at m=50, K=5) and that many unknowns need far more teaching.
AUTO_TRANSITIONS_LIMIT = 1024
ESTIMATOR_FORMAT = 'bumper_mdp.estimator/4'
#: Formats :meth:`OnlineEstimator.from_dict` still reads (v3: no step payoffs yet;
#: v2: no noise bound yet either).
READABLE_FORMATS = (ESTIMATOR_FORMAT, 'bumper_mdp.estimator/3', 'bumper_mdp.estimator/2')
#: The plausibility gate: innovations beyond this many predicted standard deviations.
DEFAULT_GATE = 6.0
#: Implausible presentations that are taken as a lasting change of the world when they
#: come within CHANGE_SPAN * CHANGE_WINDOW presentations of each other.
CHANGE_WINDOW = 3
CHANGE_SPAN = 2
#: Held-back presentations agree as a new world when a fit whose payoffs per step are
#: within this many times the old world's mean payoff per step (its prior's sd)
#: explains them all at the old world's noise.
CHANGE_PRIOR = 3.0
#: The gate's noise never counts as less than this share of the mean |payoff|: a
#: payoff that is exact in the model (Table 1) would otherwise make it a hair trigger.
GATE_NOISE_FLOOR = 0.01
#: Steps learned before their correlation is estimated, and its largest magnitude.
STEP_LAG_WARMUP = 30
MAX_STEP_LAG = 0.9
#: Normalised innovations needed before the gate opens.
WARMUP = 10
#: An innovation estimates the noise once its variance factor 1 + x'Cx/lam is below this.
INFORMATIVE = 10.0


def decision_frequencies(p: Presentation, m: int, K: int) -> np.ndarray:
    """Stage 1: ``freq[i, k]``, the share of visits to state i where k was decided."""
    counts = np.zeros((m, K))
    np.add.at(counts, (np.asarray(p.states[:-1]), np.asarray(p.decisions)), 1.0)
    visits = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(visits > 0, counts / np.maximum(visits, 1), np.nan)


def closest_pure_strategy(freq: np.ndarray) -> np.ndarray:
    """Per-state majority decision; -1 for a state the presentation never visited."""
    out = np.full(freq.shape[0], -1, dtype=int)
    seen = ~np.isnan(freq).all(axis=1)
    out[seen] = np.argmax(freq[seen], axis=1)
    return out


def transition_counts(p: Presentation, m: int, K: int) -> np.ndarray:
    """``n[k, i, j]``: how often decision k in state i led to state j in ``p``."""
    n = np.zeros((K, m, m))
    s = np.asarray(p.states)
    np.add.at(n, (np.asarray(p.decisions), s[:-1], s[1:]), 1.0)
    return n


#: A snapshot's sizes and magnitudes a learner takes (K*m*m count cells; |a number|).
MAX_CELLS = 10**7
MAX_MAGNITUDE = 1e100
#: A snapshot's payoff fit is at most this many times the largest payoff per step
#: taken: least squares of bounded payoffs stays of their order.
MAX_FIT = 10.0


@dataclass(frozen=True)
class Step:
    """What :meth:`OnlineEstimator.update` did with one presentation."""

    outcome: str          # 'learned', 'held' (implausible, kept back) or 'change'
    z: float              # innovation in predicted standard deviations (nan: no gate yet)
    discarded: int = 0    # held-back presentations dropped as outliers by this one


class OnlineEstimator:
    """
    Stages 1 to 3, fed one presentation at a time; the whole state saves and loads.

    ``regressor='transitions'`` regresses ``v_q`` on the transition counts
    ``n_q[k, i, j]`` (``m*m*K`` unknowns ``R[k, i, j]``), which is exact in the model;
    ``'paper'`` regresses it on the visit counts ``n_q[k, i]`` (``m*K`` unknowns
    ``r[k, i]``), as the paper words it; it is biased (the step's payoff depends on
    the next state, which also drives the following visits) but scales. ``'auto'``
    (the default) takes the transitions regressor while ``m*m*K`` is at most
    ``AUTO_TRANSITIONS_LIMIT``, the paper's beyond. ``forgetting`` applies to the RLS and to the
    transition counts alike, so both follow a drifting room or operator. ``prior`` is
    the Dirichlet pseudo-count per row of ``P_hat``, spread uniformly.

    Every update is all or nothing: a presentation that does not fit, or whose
    update would leave a non-finite number anywhere, raises InputError and changes
    nothing. The noise variance ``s2`` of a presentation's payoff is estimated from
    the normalised innovations ``e**2 / (1 + x'Cx/lam)`` once predictions are
    informative; after ``WARMUP`` of them a presentation whose innovation exceeds
    ``gate`` predicted standard deviations (the noise counted as at least
    ``GATE_NOISE_FLOOR`` of the mean |payoff|) is implausible and held back. One that
    stays isolated is dropped (``outliers``) once ``CHANGE_SPAN * change_window``
    presentations have followed it; ``change_window`` of them within that span are a
    lasting change of the world (``changes``): the posterior is widened and they are
    learned.
    """

    def __init__(self, m: int, K: int, regressor: str = DEFAULT_REGRESSOR,
                 forgetting: float = 1.0, prior: float = 1.0,
                 initial_covariance: float = 1e4, gate: float = DEFAULT_GATE,
                 change_window: int = CHANGE_WINDOW, keep_history: bool = True) -> None:
        if regressor not in REGRESSORS:
            raise InputError('regressor', regressor, f'must be one of {list(REGRESSORS)}')
        if not 0.0 < forgetting <= 1.0:
            raise InputError('forgetting', forgetting, 'must be in (0, 1]')
        if not prior > 0.0:
            raise InputError('prior', prior, 'must be > 0 so unvisited rows are defined')
        if not gate >= 0.0:
            raise InputError('gate', gate, 'must be >= 0 (0: no plausibility gate)')
        if not change_window >= 1:
            raise InputError('change_window', change_window, 'must be >= 1')
        self.m, self.K = int(m), int(K)
        if regressor == 'auto':
            regressor = 'transitions' if self.m * self.m * self.K <= AUTO_TRANSITIONS_LIMIT \
                else 'paper'
        self.regressor = regressor
        self.forgetting = float(forgetting)
        self.prior = float(prior)
        self.gate, self.change_window = float(gate), int(change_window)
        n = self.K * self.m * (self.m if regressor == 'transitions' else 1)
        self.rls = RecursiveLeastSquares(n, forgetting, initial_covariance)
        self.counts = np.zeros((self.K, self.m, self.m))
        self.presentations = 0
        self.s2, self.s2_weight, self.s2_count = 0.0, 0.0, 0  # noise variance estimate
        self.scale = 0.0      # mean |payoff| of the presentations learned
        self.step_mean = 0.0  # mean payoff per step
        #: (offer number, presentation) kept back as implausible
        self.held: List[Tuple[int, Presentation]] = []
        self.offered = 0      # valid presentations offered to update()
        self.outliers = 0     # held-back presentations dropped
        self.changes = 0      # lasting changes detected
        self.keep_history = bool(keep_history)
        #: With the transitions regressor, the paper regressor fitted beside it on the
        #: same presentations: its unknowns are per (state, decision), so its
        #: innovations are informative after ~K*m presentations instead of ~K*m*m, and
        #: their variance (noise plus the spread of the transitions, which it does not
        #: model) bounds the noise from above until the transitions' own innovations
        #: can say (mdp.posterior.noise_variance).
        self.bound: Optional[OnlineEstimator] = None
        if regressor == 'transitions':
            self.bound = OnlineEstimator(self.m, self.K, 'paper', self.forgetting, self.prior,
                                         initial_covariance, gate=0.0, keep_history=False)
        self.strategies: List[List[int]] = []  # stage 1: closest pure strategy per one
        self.frequencies: List[Any] = []  # stage 1: freq[i][k] per presentation
        self.payoffs: List[float] = []    # each presentation's total payoff
        self.steps: List[int] = []        # each presentation's number of decisions
        #: Residuals of consecutive steps: (sum r_t r_t+1, sum r_t^2), forgetting-weighted.
        self.lags: Tuple[float, float] = (0.0, 0.0)
        self.step_observations = 0   # step payoffs learned from
        self.total_observations = 0  # totals learned from (of steps without a payoff)
        #: The payoffs cannot be negative (a presentation of a path or an area was
        #: learned): the point estimates are kept >= 0.
        self.nonnegative = False
        #: What the payoffs learned measure (``payoff_kind``; None until one said so):
        #: a presentation of another kind is refused, paths and scores never mix.
        self.payoff_kind: Optional[str] = None
        #: (key, {name: value}) derived once per update
        self._cache: Optional[Tuple[Tuple[Any, ...], Dict[str, Any]]] = None

    # -- updates -------------------------------------------------------------------------
    def regressor_of(self, p: Presentation) -> np.ndarray:
        """Return the regressor row of a presentation."""
        n = transition_counts(p, self.m, self.K)
        return n.ravel() if self.regressor == 'transitions' else n.sum(axis=2).ravel()

    @property
    def step_correlation(self) -> float:
        """
        Return the correlation of consecutive steps' noises, as the residuals show it.

        0 until ``STEP_LAG_WARMUP`` steps were seen, and within +-``MAX_STEP_LAG``: in a
        room a long path is followed by a short one (a 90 degree turn changes the axis
        the robot crosses), -0.5 to -0.64 in the L room; simulated steps have none.
        """
        num, den = self.lags
        if self.step_observations < STEP_LAG_WARMUP or den <= 0.0:
            return 0.0
        return float(np.clip(num / den, -MAX_STEP_LAG, MAX_STEP_LAG))

    @property
    def gate_open(self) -> bool:
        """Whether there are enough innovations to judge a presentation's plausibility."""
        return self.gate > 0.0 and self.s2_count >= WARMUP and self.s2 > 0.0

    def update(self, p: Presentation) -> Step:
        """
        Take one presentation; returns a :class:`Step`.

        Raises InputError (and changes nothing) if it does not fit or its update would
        make an estimate non-finite.
        """
        p.check(self.m, self.K)
        if p.kind is not None and self.payoff_kind not in (None, p.kind):
            raise InputError('payoff_kind', p.kind, f'this learner learns '
                             f'{self.payoff_kind} payoffs; another kind needs a learner '
                             'of its own (another checkpoint)')
        self.offered += 1
        span = CHANGE_SPAN * self.change_window
        stale = [q for n, q in self.held if self.offered - n > span]
        z = float('nan')
        if self.gate_open:
            z = self._plausibility(p)
            if z > self.gate:
                self._drop_stale(len(stale))
                self.held.append((self.offered, p))
                if len(self.held) < self.change_window:
                    return Step('held', z, len(stale))
                if not self._agree([q for _, q in self.held]):
                    # outliers that contradict each other are no new world: the oldest
                    # is dropped, the others wait for presentations that agree
                    self._drop_stale(1)
                    return Step('held', z, len(stale))
                held, self.held = self.held, []
                self._widen(len(held[0][1].decisions))
                for _, q in held:
                    try:
                        self._learn(q)
                    except InputError:
                        self.outliers += 1
                self.changes += 1
                return Step('change', z, len(stale))
        self._learn(p)
        self._drop_stale(len(stale))
        return Step('learned', z, len(stale))

    #: The gate noise of the world before a change, while a trial copy judges whether
    #: held-back presentations agree (:meth:`_agree`); None: its own.
    _judged_noise: Optional[float] = None

    def _gate_noise(self) -> float:
        """Return the noise variance the gate counts: ``s2``, at least its floor."""
        if self._judged_noise is not None:
            return self._judged_noise
        scale = min(self.scale, MAX_MAGNITUDE)  # bounded payoffs: no square overflows
        return max(self.s2, (GATE_NOISE_FLOOR * scale) ** 2)

    def _first_guess(self, p: Presentation) -> np.ndarray:
        """Return the unknowns' fit, or before any update ``p``'s mean payoff per step."""
        return self.rls.theta if self.rls.updates else \
            np.full(self.rls.n, p.payoff / len(p.decisions))

    def _z(self, e: float, s: float) -> float:
        """How implausible an innovation ``e`` (variance factor ``s``) is, in sds."""
        with np.errstate(over='ignore', invalid='ignore'):
            return float(abs(e) / np.sqrt(self._gate_noise() * s))

    def _agree(self, held: List[Presentation]) -> bool:
        """
        Whether ``held`` presentations agree: one new fit explains them all.

        A trial copy is widened as a change would widen it and learns them in turn;
        each after the first must be plausible (within the gate) under the fit of
        those before it, at the noise of the world before: a new world is as noisy
        as the old one, only its payoffs moved. A lasting change does; outliers that
        contradict each other (1e12, then -1e300; +3e7, -3e7, +3e7) do not. (Judged
        at the trial's own noise, the first outlier swelled it until the next one,
        of the other sign, looked plausible, and alternating outliers confirmed
        changes that left the estimates off by 50x.)
        """
        import copy
        trial = copy.deepcopy(self)
        trial.held, trial.bound = [], None
        trial._widen(len(held[0].decisions))
        noise = trial._judged_noise = self._gate_noise()
        # a new world's payoffs are of the old one's order: the trial's prior says so
        # (the change itself widens to max_variance once it is confirmed)
        spread = (CHANGE_PRIOR * max(abs(self.step_mean), 1e-9)) ** 2
        trial.rls.C = np.eye(trial.rls.n) * min(spread / noise, trial.rls.max_variance)
        for n, q in enumerate(held):
            if n and not trial._plausibility(q) <= trial.gate:
                return False
            try:
                trial._learn(q)
            except InputError:
                return False
        return True

    def _drop_stale(self, n: int) -> None:
        """Drop the ``n`` oldest held-back presentations: isolated outliers after all."""
        self.held = self.held[n:]
        self.outliers += n

    def _plausibility(self, p: Presentation) -> float:
        """
        How implausible a presentation is under the fit, in predicted sds.

        From its total's innovation; with step payoffs, from the innovation of every
        unknown its steps observe at once (a chi-square of as many degrees of freedom
        as rows, as a normal deviate by Wilson and Hilferty's cube root), which sees a
        change of any one payoff, not only of their sum.
        """
        if not p.scored_steps:
            return self._z(*self._innovation(p))
        X, y = self._step_rows(p)
        rls = self.rls
        theta = self._first_guess(p)
        nz = np.flatnonzero(np.abs(X).sum(axis=0))
        with np.errstate(all='ignore'):
            e = y - X[:, nz] @ theta[nz]
            F = np.eye(len(y)) + X[:, nz] @ rls.C[np.ix_(nz, nz)] @ X[:, nz].T / \
                rls.forgetting
            chi2 = float(e @ np.linalg.solve(F, e)) / self._gate_noise()
            r = len(y)
            z = ((chi2 / r) ** (1.0 / 3.0) - (1.0 - 2.0 / (9.0 * r))) / np.sqrt(2.0 / (9.0 * r))
        return float(z) if np.isfinite(z) else float('inf')

    def _innovation(self, p: Presentation) -> Tuple[float, float]:
        theta0 = self._first_guess(p)
        x = self.regressor_of(p)
        nz = np.flatnonzero(x)
        e = p.payoff - float(x[nz] @ theta0[nz])
        return e, self.rls.innovation(x, p.payoff)[1]

    def _learn(self, p: Presentation) -> None:
        x, y = self.regressor_of(p), p.payoff
        rls = self.rls
        theta_before = rls.theta
        if rls.updates == 0:
            # Uninformative prior on the right scale: every unknown starts at the first
            # presentation's mean payoff per step, not at 0 (which would rank every
            # pair not yet demonstrated as worthless). Both regressors' unknowns are
            # per-step payoffs.
            rls.theta = self._first_guess(p)
        scored = p.scored_steps
        try:
            with np.errstate(all='ignore'):  # overflow shows as non-finite, refused below
                lag: Optional[Tuple[float, float]] = None
                noise: List[Tuple[float, int]]
                if scored:
                    theta, C, noise, lag = self._steps_proposal(p)
                else:
                    e, s = rls.innovation(x, y)
                    theta, C, _ = rls.proposal(x, y)
                    noise = []
                    if s < INFORMATIVE:
                        u = e * e / s
                        if self.gate_open:
                            u = min(u, self.gate ** 2 * self.s2)  # one cannot swamp it
                        noise = [(u, 1)]
        finally:
            rls.theta = theta_before
        counts = self.counts * self.forgetting + transition_counts(p, self.m, self.K)
        s2, weight, count = self.s2, self.s2_weight, self.s2_count
        scale = self.scale + (abs(y) - self.scale) / (self.presentations + 1)
        step_mean = self.step_mean + (y / len(p.decisions) - self.step_mean) / \
            (self.presentations + 1)
        for u, dof in noise:  # (mean noise sample, how many it is worth)
            weight = weight * self.forgetting + dof
            s2, count = s2 + (u - s2) * dof / weight, count + dof
        lags = self.lags
        if lag is not None:
            lags = (self.lags[0] * self.forgetting + lag[0],
                    self.lags[1] * self.forgetting + lag[1])
        if not (np.isfinite(theta).all() and np.isfinite(C).all() and np.isfinite(s2) and
                np.isfinite(counts).all() and np.isfinite(scale) and
                np.isfinite(step_mean) and np.isfinite(lags).all()):
            raise InputError('payoff', y, 'refused: the estimates would not stay finite')
        if self.bound is not None:
            # all or nothing itself; nothing above is committed yet. It bounds the
            # noise of a presentation's total, so it learns the totals.
            self.bound._learn(p.totals_only())
        rls.commit(theta, C)
        self.nonnegative = self.nonnegative or p.nonnegative
        self.payoff_kind = self.payoff_kind or p.kind
        self.counts, self.s2, self.s2_weight, self.s2_count = counts, s2, weight, count
        self.scale, self.step_mean = scale, step_mean
        self.lags = lags
        self.presentations += 1
        self.step_observations += scored
        self.total_observations += scored < len(p.decisions)
        if self.keep_history:
            freq = decision_frequencies(p, self.m, self.K)
            self.strategies.append(closest_pure_strategy(freq).tolist())
            # real operators mix: keep how much (None for a state not visited)
            self.frequencies.append([None if np.isnan(row).any() else row.tolist()
                                     for row in freq])
            self.payoffs.append(float(p.payoff))
            self.steps.append(len(p.decisions))

    def _cell(self, k: int, i: int, j: int) -> int:
        """Index of the unknown a step (decision k in state i, to state j) observes."""
        return (k * self.m + i) * self.m + j if self.regressor == 'transitions' \
            else k * self.m + i

    def _step_rows(self, p: Presentation) -> Tuple[np.ndarray, np.ndarray]:
        """
        ``(X, y)``: the rows of a presentation's step payoffs, in a total's units.

        One row per step with a payoff, ``sqrt(N)`` times its unknown's indicator and
        its payoff (the noises of ``N`` steps add up to a total's). Consecutive steps'
        noises are correlated (``step_correlation``, AR(1)): each run of scored steps is
        whitened (Prais and Winsten), ``(row_t - rho row_{t-1}) / sqrt(1 - rho^2)``, so
        its rows' noises are independent with a total's variance again. The steps
        without a payoff make one more row: the total minus the given payoffs, on their
        transition counts.
        """
        assert p.step_payoffs is not None
        N, n = len(p.decisions), self.rls.n
        w, rho = math.sqrt(N), self.step_correlation
        scale = 1.0 / math.sqrt(1.0 - rho * rho)
        rows: List[np.ndarray] = []
        ys: List[float] = []
        rest = np.zeros(n)
        prev: Optional[Tuple[np.ndarray, float]] = None
        for t, (k, v) in enumerate(zip(p.decisions, p.step_payoffs)):
            c = self._cell(k, p.states[t], p.states[t + 1])
            if v is None:
                rest[c] += 1.0
                prev = None
                continue
            row = np.zeros(n)
            row[c] = w
            y = w * v
            if prev is not None and rho:
                row_w = (row - rho * prev[0]) * scale
                y_w = (y - rho * prev[1]) * scale
            else:
                row_w, y_w = row, y
            rows.append(row_w)
            ys.append(y_w)
            prev = (row, y)
        if rest.any():
            rows.append(rest)
            ys.append(p.payoff - math.fsum(v for v in p.step_payoffs if v is not None))
        return np.array(rows), np.array(ys)

    def _steps_proposal(self, p: Presentation) -> Tuple[
            np.ndarray, np.ndarray, List[Tuple[float, int]], Tuple[float, float]]:
        """
        ``(theta, C, noise, lag)`` of a presentation with step payoffs, one block update.

        ``noise``: the block's normalised innovations in the directions where the
        prediction was informative (variance factor below ``INFORMATIVE``, as for a
        total: within the first presentation, the differences between the steps of
        one unknown), their mean and how many. ``lag``: the steps' residuals after the
        update, ``(sum r_t r_t+1, sum r_t^2)`` over runs of scored steps, for
        ``step_correlation``.
        """
        rls = self.rls
        assert p.step_payoffs is not None
        X, y = self._step_rows(p)
        theta, C, e, S = rls.block_proposal(X, y)
        noise: List[Tuple[float, int]] = []
        lam, Q = np.linalg.eigh(S / rls.forgetting)
        keep = lam < INFORMATIVE
        if keep.any():
            u = (Q[:, keep].T @ e) ** 2 / lam[keep]
            if self.gate_open:
                u = np.minimum(u, self.gate ** 2 * self.s2)
            noise.append((float(u.mean()), int(keep.sum())))
        num = den = 0.0
        last: Optional[float] = None
        for t, (k, v) in enumerate(zip(p.decisions, p.step_payoffs)):
            if v is None:
                last = None
                continue
            r = v - theta[self._cell(k, p.states[t], p.states[t + 1])]
            den += r * r
            if last is not None:
                num += r * last
            last = r
        return theta, C, noise, (num, den)

    def _widen(self, steps: int) -> None:
        """Widen after a lasting change: forget the payoff fit, keep the counts as a prior."""
        if self.bound is not None:
            self.bound._widen(steps)
        self.rls.widen()
        total = self.counts.sum()
        if total > steps:
            self.counts *= steps / total

    # -- estimates -----------------------------------------------------------------------
    @property
    def visits(self) -> np.ndarray:
        """``visits[k, i]``: (forgetting-weighted) number of times k was decided in i."""
        return np.asarray(self.counts.sum(axis=2))

    @property
    def visited(self) -> np.ndarray:
        """``visited[k, i]``: whether decision k was ever taken in state i."""
        return self.visits > 0

    @property
    def P_hat(self) -> np.ndarray:
        """Stage 2: normalised counts with the prior; unvisited rows are uniform."""
        a = self.counts + self.prior / self.m
        return np.asarray(a / a.sum(axis=2, keepdims=True))

    def _cached(self) -> Dict[str, Any]:
        """Return this update's cache: what is derived from the estimates, once each."""
        key = (id(self.rls), self.rls.updates, self.presentations, self.changes,
               self.nonnegative, self.s2, self.s2_count)
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, {})
        return self._cache[1]

    def payoff_moments(self) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the payoff posterior's mean and a square root of its covariance.

        :func:`bumper_mdp.mdp.posterior.payoff_posterior`, computed once per update:
        the point estimates and the posterior samples both start from it.
        """
        cache = self._cached()
        if 'moments' not in cache:
            from bumper_mdp.mdp.posterior import payoff_posterior
            mean, root = payoff_posterior(self)
            mean.setflags(write=False)
            root.setflags(write=False)
            cache['moments'] = (mean, root)
        moments: Tuple[np.ndarray, np.ndarray] = cache['moments']
        return moments

    @property
    def theta_hat(self) -> np.ndarray:
        """
        Return the point estimates of the payoff unknowns: the posterior's mean.

        The mean of :meth:`payoff_moments`, the same posterior the confidence and
        the credible intervals come from, so a point estimate and its own interval
        agree; with fewer presentations than unknowns the raw least-squares fit
        (``rls.theta``) extrapolates far beyond anything shown. With
        ``nonnegative`` the mean is projected onto the payoffs >= 0 in the
        posterior's own metric (the most probable point that is not negative).
        """
        cache = self._cached()
        if 'theta' not in cache:
            cache['theta'] = self._point_estimate()
        theta: np.ndarray = cache['theta']
        return theta

    def _point_estimate(self) -> np.ndarray:
        theta: Optional[np.ndarray] = None
        if self.presentations:
            from bumper_mdp.mdp.posterior import nonnegative_mean
            try:
                with np.errstate(all='ignore'):
                    theta, root = self.payoff_moments()
                    if self.nonnegative and (theta < 0.0).any():
                        theta = nonnegative_mean(theta, root)
            except (OverflowError, ValueError, np.linalg.LinAlgError):
                theta = None
        if theta is None or not np.isfinite(theta).all():
            # payoffs near the float limits: the posterior's squares overflow
            theta = np.maximum(self.rls.theta, 0.0) if self.nonnegative \
                else self.rls.theta
        theta = theta.copy()
        theta.setflags(write=False)
        return theta

    @property
    def R_hat(self) -> np.ndarray:
        """Per-transition payoffs (transitions regressor only), shape (K, m, m)."""
        if self.regressor != 'transitions':
            raise InputError('regressor', self.regressor, 'has no per-transition payoffs')
        return self.theta_hat.reshape(self.K, self.m, self.m)

    @property
    def r_hat(self) -> np.ndarray:
        """Return the expected one-step payoff estimates ``r_hat[k, i]``, (K, m)."""
        if self.regressor == 'transitions':
            return np.asarray(np.einsum('kij,kij->ki', self.P_hat, self.R_hat))
        return self.theta_hat.reshape(self.K, self.m).copy()

    @property
    def covariance_trace(self) -> float:
        """Trace of the RLS covariance: how uncertain the payoff estimates still are."""
        return float(np.trace(self.rls.C))

    def unvisited(self) -> List[Tuple[int, int]]:
        """0-based (state, decision) pairs never seen; the learner cannot rank them."""
        return [(i, k) for i in range(self.m) for k in range(self.K) if not self.visited[k, i]]

    def identifiable(self) -> bool:
        """Whether every (state, decision) pair was seen, so all strategies can be ranked."""
        return self.presentations > 0 and bool(self.visited.all())

    def solve(self, method: str = 'policy-iteration') -> Solution:
        """Direct problem on the estimates; MultichainError if P_hat is multichain."""
        return solve(self.P_hat, self.r_hat, method)

    def best_demonstrated(self) -> Optional[Tuple[int, ...]]:
        """Naive baseline: the demonstrated strategy with the best mean payoff per step."""
        scores: Dict[Tuple[int, ...], List[float]] = {}
        for f, v, n in zip(self.strategies, self.payoffs, self.steps):
            scores.setdefault(tuple(f), []).append(v / n)
        return max(scores, key=lambda f: float(np.mean(scores[f]))) if scores else None

    # -- persistence ---------------------------------------------------------------------
    def to_dict(self) -> Dict[str, Any]:
        """Whole state as plain data (JSON-ready); the history only if it is kept."""
        out: Dict[str, Any] = {
               'format': ESTIMATOR_FORMAT, 'm': self.m, 'K': self.K,
               'regressor': self.regressor, 'forgetting': self.forgetting,
               'prior': self.prior, 'gate': self.gate, 'change_window': self.change_window,
               'rls': self.rls.to_dict(), 'counts': self.counts.tolist(),
               'presentations': self.presentations,
               'noise': {'s2': self.s2, 'weight': self.s2_weight, 'count': self.s2_count,
                         'scale': self.scale, 'step_mean': self.step_mean},
               'held': [[n, list(map(int, q.states)), list(map(int, q.decisions)),
                         q.payoff] + ([list(q.step_payoffs)] if q.step_payoffs else [])
                        for n, q in self.held], 'offered': self.offered,
               'observations': {'steps': self.step_observations,
                                'totals': self.total_observations,
                                'lags': list(self.lags)},
               'outliers': self.outliers, 'changes': self.changes,
               'keep_history': self.keep_history, 'nonnegative': self.nonnegative,
               'payoff_kind': self.payoff_kind,
               'bound': self.bound.to_dict() if self.bound is not None else None}
        if self.keep_history:
            out.update(strategies=self.strategies, frequencies=self.frequencies,
                       payoffs=self.payoffs, steps=self.steps)
        return out

    @classmethod
    def from_dict(cls, data: Any) -> 'OnlineEstimator':
        """Inverse of :meth:`to_dict`; InputError naming the field if it does not fit."""
        if not isinstance(data, dict) or data.get('format') not in READABLE_FORMATS:
            raise InputError('format', data.get('format') if isinstance(data, dict) else data,
                             f'not a {ESTIMATOR_FORMAT} checkpoint')
        check_sizes(data)  # before anything is allocated by the file's say
        try:
            est = cls(data['m'], data['K'], data['regressor'], data['forgetting'],
                      data['prior'], gate=data['gate'], change_window=data['change_window'],
                      keep_history=data['keep_history'])
            est.rls = RecursiveLeastSquares.from_dict(data['rls'])
            est.counts = np.array(data['counts'], float).reshape(est.K, est.m, est.m)
            est.presentations = int(data['presentations'])
            noise = data['noise']
            est.s2, est.s2_weight = float(noise['s2']), float(noise['weight'])
            est.s2_count, est.scale = int(noise['count']), float(noise['scale'])
            est.step_mean = float(noise['step_mean'])
            est.held = [(int(n), Presentation(
                tuple(st), tuple(dc), float(v), step_payoffs=tuple(
                    None if x is None else float(x) for x in rest[0]) if rest else None))
                for n, st, dc, v, *rest in data['held']]
            seen = data.get('observations', {})  # v3 and before: totals only
            est.step_observations = int(seen.get('steps', 0))
            est.total_observations = int(seen.get('totals', est.presentations))
            lags = tuple(float(x) for x in seen.get('lags', (0.0, 0.0)))
            if len(lags) != 2 or not all(math.isfinite(x) for x in lags):
                raise ValueError(f'observations.lags: {lags!r}')
            est.lags = (lags[0], lags[1])
            est.offered = int(data['offered'])
            est.outliers, est.changes = int(data['outliers']), int(data['changes'])
            est.nonnegative = bool(data.get('nonnegative', False))
            kind = data.get('payoff_kind')
            if kind is not None and kind not in PAYOFFS:
                raise InputError('payoff_kind', kind, f'must be one of {list(PAYOFFS)}')
            est.payoff_kind = kind
            bound = data.get('bound')  # a v2 checkpoint has none: no bound until reset
            est.bound = cls.from_dict(bound) if bound is not None else None
            if est.keep_history:
                est.strategies = [list(map(int, f)) for f in data['strategies']]
                est.frequencies = list(data['frequencies'])
                est.payoffs = [float(v) for v in data['payoffs']]
                est.steps = [int(n) for n in data['steps']]
        except InputError:
            raise  # it names its field already
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as e:
            raise InputError('checkpoint', str(e), 'missing or malformed field') from None
        if est.rls.n != est.K * est.m * (est.m if est.regressor == 'transitions' else 1):
            raise InputError('rls.n', est.rls.n, 'does not match m, K and regressor')
        for _, q in est.held:
            q.check(est.m, est.K)
        finite = [est.rls.theta, est.rls.C, est.counts, np.array(est.s2)]
        if not all(np.isfinite(a).all() for a in finite):
            raise InputError('checkpoint', 'estimates', 'holds non-finite numbers')
        for name, value in (('noise.s2', est.s2), ('noise.weight', est.s2_weight),
                            ('noise.scale', est.scale), ('noise.step_mean', est.step_mean),
                            ('rls.max_variance', est.rls.max_variance),
                            ('forgetting', est.forgetting), ('prior', est.prior)):
            if not (math.isfinite(value) and abs(value) <= MAX_MAGNITUDE):
                raise InputError(f'estimator.{name}', value, f'must be a finite number of '
                                 f'magnitude at most {MAX_MAGNITUDE:g}')
        if np.abs(est.rls.theta).max(initial=0.0) > MAX_MAGNITUDE or est.offered < 0 or \
                est.presentations < 0:
            raise InputError('estimator', 'theta, offered, presentations',
                             'out of range: not a snapshot this package wrote')
        est.check_learned()
        return est

    def check_learned(self) -> None:
        """
        Refuse numbers no learning of valid presentations can give (a crafted snapshot).

        Counts are never negative; the payoff fit is of the order of the payoffs
        taken (each at most ``MAX_STEP_PAYOFF`` per step); the covariance is
        symmetric and positive semi-definite; noise figures are >= 0; the counters
        fit each other. Each would otherwise pass quietly and break the learner
        for good: negative counts published no strategy ever, a fit of 1e99 held
        back every valid presentation.
        """
        if (self.counts < 0).any():
            raise InputError('estimator.counts', float(self.counts.min()), 'must be >= 0')
        for name, value, lo, hi in (('gate', self.gate, 0.0, 1e6),
                                    ('forgetting', self.forgetting, 1e-6, 1.0),
                                    ('prior', self.prior, 1e-9, 1e9),
                                    ('change_window', self.change_window, 1, 10_000)):
            if not lo <= value <= hi:  # a learner's settings: their parameters' ranges
                raise InputError(f'estimator.{name}', value, f'must be in [{lo:g}, {hi:g}]')
        bound = MAX_FIT * MAX_STEP_PAYOFF
        for name, a in (('rls.theta', self.rls.theta), ('noise.step_mean',
                                                        np.array(self.step_mean))):
            worst = float(np.abs(a).max(initial=0.0))
            if worst > bound:
                raise InputError(f'estimator.{name}', worst, f'beyond any fit of payoffs of '
                                 f'at most {MAX_STEP_PAYOFF:g} per step ({bound:g})')
        C = self.rls.C
        if not np.allclose(C, C.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.abs(C).max()))):
            raise InputError('estimator.rls.C', 'not symmetric', 'must be a covariance')
        low = float(np.linalg.eigvalsh(0.5 * (C + C.T)).min(initial=0.0)) if C.size else 0.0
        if low < -1e-9 * max(1.0, float(np.abs(C).max())):
            raise InputError('estimator.rls.C', f'eigenvalue {low:.3g}',
                             'must be positive semi-definite')
        for name, value in (('noise.s2', self.s2), ('noise.weight', self.s2_weight),
                            ('noise.scale', self.scale), ('noise.count', self.s2_count),
                            ('outliers', self.outliers), ('changes', self.changes)):
            if value < 0:
                raise InputError(f'estimator.{name}', value, 'must be >= 0')
        if len(self.held) > self.change_window:
            raise InputError('estimator.held', len(self.held), f'at most change_window '
                             f'({self.change_window}) presentations are held back')


def check_sizes(data: Dict[str, Any]) -> None:
    """
    Refuse an estimator record whose sizes a learner could not hold, before allocating.

    ``m`` and ``K`` whole numbers with K*m*m at most ``MAX_CELLS`` (the count array),
    and ``rls.n`` what they and the regressor make.
    """
    m, K = data.get('m'), data.get('K')
    for name, v in (('m', m), ('K', K)):
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_CELLS:
            raise InputError(f'estimator.{name}', v, 'must be a whole number >= 1')
    assert isinstance(m, int) and isinstance(K, int)
    if K * m * m > MAX_CELLS:
        raise InputError('estimator.m', m, f'K*m*m = {K * m * m} cells, more than '
                         f'{MAX_CELLS:,} a learner holds')
    rls = data.get('rls')
    n = rls.get('n') if isinstance(rls, dict) else None
    expected = K * m * (m if data.get('regressor') == 'transitions' else 1)
    if n != expected:
        raise InputError('estimator.rls.n', n, f'must be {expected} for m={m}, K={K} and '
                         f"regressor {data.get('regressor')!r}")


def learn(presentations: Iterable[Presentation], m: int, K: int,
          **kwargs: Any) -> OnlineEstimator:
    """Run the three stages over ``presentations``; returns the estimator."""
    est = OnlineEstimator(m, K, **kwargs)
    for p in presentations:
        est.update(p)
    return est

"""
Reaction discovery: the learner proposes reactions it was never shown (no ROS).

A reaction is "back up, then turn in place by an angle"; the **reaction space** is
the family of angles the user allows (a range and a resolution, or a list). The
operator's reactions are members of it: each step is learned at the angle the robot
actually turned, snapped to the nearest candidate.

What :class:`Discovery` keeps, per state ``i`` and candidate angle ``c``: the steps
seen (their count, the mean and the spread of their payoffs) and where the next
bump was. From them:

* **payoffs** ``r[c, i]``: a Gaussian process over the angle per state, on the circle
  (a periodic squared-exponential kernel, so +180 and -180 degrees are one reaction),
  fitted to each candidate's mean payoff with its own noise ``s^2 / n``. Its length
  scale and spread are chosen per state by the marginal likelihood on a grid:
  neighbouring angles share what is learned as far as the data say they are alike;
* **transitions** ``P[c, i, :]``: the next-bump counts with one prior count spread by
  the state's transitions under every reaction;
* **the incumbent**: the optimum of the posterior means over the candidates with at
  least ``MIN_STEPS`` steps in that state (the direct problem over candidates, by
  policy iteration): a reaction is run as best only once it was seen;
* **a trial**: the optimum of one posterior sample (Thompson), changed in one state
  only (the one whose sampled gain is largest), among the candidates not
  **retired**: a candidate whose upper bound is below the incumbent's lower bound in
  that state is clearly worse and not tried again while that holds;
* **the budget**: trials take at most ``max_trial_share`` of the bumps;
* **on-policy records**: a presentation driven wholly with one strategy is a record
  (its mean payoff per step) of every strategy that decides alike in the states it
  went to: any of them would have driven it so. A chain over the states need not be
  Markov in a room, and then it misjudges whole strategies (a strategy that settles
  into a repeating path is worth more than the chain predicts). So a strategy's value
  is the chain's prediction as a prior, with a spread of :data:`MODEL_MISFIT` of it,
  updated by its record (the presentations' spread pooled over the records): once the
  record is confident, it overrules the prediction. The incumbent is the best of the
  chain's optimum and the recorded strategies by that value.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError, shown
from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.mdp.context import shared_mirrors_of, zones_of
from bumper_mdp.mdp.direct import mean_payoff, policy_iteration, stationary_distribution
from bumper_mdp.mdp.model import ControlledMarkovChain

#: A candidate is run as the best reaction in a state only after this many steps there
#: (1: once seen; docs/benchmarks.md compares it with 3).
MIN_STEPS = 1
#: The bounds that retire a candidate: posterior mean -+ this many sds.
RETIRE_Z = 2.0
#: Default share of bumps that may be trials.
DEFAULT_TRIAL_SHARE = 0.2
#: How far (a share of it) the chain's prediction of a whole strategy may be off: the
#: prior spread of a strategy's value before its record (chains over bumper zones were
#: 19-32% off in the shipped rooms).
MODEL_MISFIT = 0.25
#: A record's decision in a state its presentations never went to.
UNVISITED = -1
#: Strategies with records kept; the least driven go first beyond it.
MAX_RECORDS = 256
#: Correlations between the contexts of one zone the marginal likelihood chooses from.
GROUP_CORRELATIONS = (0.0, 0.5, 0.8, 0.95)
#: Correlations between a zone and its mirror image (a turn of ``a`` in one, ``-a`` in
#: the other) the marginal likelihood chooses from.
MIRROR_CORRELATIONS = (0.0, 0.5, 0.9)
#: Length scales (rad) the marginal likelihood chooses from, per state.
LENGTH_SCALES = (0.13, 0.26, 0.52, 1.05)
#: The default reaction space: turns of 45 to 180 degrees either way, every 15.
DEFAULT_RANGE = (math.radians(45.0), math.pi)
DEFAULT_RESOLUTION = math.radians(15.0)
#: The bounds of a space's ``tolerance`` (rad): how far a driven turn may be from its
#: candidate (closed on odometry, turns land within 3 degrees; docs/benchmarks.md).
TURN_TOLERANCE = (math.radians(5.0), math.radians(15.0))


def _same(a: float, b: float) -> bool:
    return abs(wrap_angle(a - b)) < 1e-6


@dataclass(frozen=True)
class ReactionSpace:
    """The candidate turn angles (rad, + = left): ``angles`` sorted, unique on the circle."""

    angles: Tuple[float, ...]

    @classmethod
    def from_range(cls, smallest: float, largest: float, resolution: float) -> 'ReactionSpace':
        """Build the turns of ``smallest``..``largest`` rad either way, every ``resolution``."""
        for name, v in (('reaction_range[0]', smallest), ('reaction_range[1]', largest),
                        ('reaction_resolution', resolution)):
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(name, v, 'must be a finite number')
        if not 0.0 <= smallest <= largest <= math.pi:
            raise InputError('reaction_range', [smallest, largest],
                             'must be 0 <= smallest <= largest <= pi (turns either way)')
        if not math.radians(1.0) <= resolution <= math.pi:
            raise InputError('reaction_resolution', resolution, 'must be in [1 deg, pi]')
        n = int(math.floor((largest - smallest) / resolution + 1e-9))
        sizes = [smallest + j * resolution for j in range(n + 1)]
        angles = [s * sign for s in sizes for sign in (1.0, -1.0)]
        return cls.from_list(angles)

    @classmethod
    def from_list(cls, angles: Sequence[Any], field: str = 'reaction_angles') -> 'ReactionSpace':
        """Build an explicit list of turn angles (rad); duplicates on the circle count once."""
        out: List[float] = []
        for n, a in enumerate(angles):
            if isinstance(a, bool) or not isinstance(a, (int, float)) or \
                    not math.isfinite(a) or abs(a) > math.pi:
                raise InputError(f'{field}[{n}]', a, 'must be a finite angle in [-pi, pi]')
            a = math.pi if _same(a, math.pi) else float(a)
            if not any(_same(a, b) for b in out):
                out.append(a)
        if not out:
            raise InputError(field, list(angles), 'needs at least one angle')
        return cls(tuple(sorted(out)))

    def __len__(self) -> int:
        return len(self.angles)

    def nearest(self, angle: float) -> int:
        """Return the 0-based candidate nearest to a turn (rad)."""
        return int(np.argmin([abs(wrap_angle(angle - a)) for a in self.angles]))

    @property
    def tolerance(self) -> float:
        """
        How far (rad) a turn may be from its candidate and still be that candidate.

        Half the smallest spacing of the candidates, within ``TURN_TOLERANCE``: a turn
        of 3 degrees is no turn of 45 degrees, and is not learned as one.
        """
        a = sorted(self.angles)
        gaps = [abs(wrap_angle(y - x)) for x, y in zip(a, a[1:] + a[:1])] if len(a) > 1 \
            else [2 * math.pi]
        lo, hi = TURN_TOLERANCE
        return min(max(min(gaps) / 2.0, lo), hi)

    def candidate(self, angle: float) -> Optional[int]:
        """Return the candidate of a turn (rad), or None if it is outside the space."""
        c = self.nearest(angle)
        return c if abs(wrap_angle(angle - self.angles[c])) <= self.tolerance else None


def _kernel(a: np.ndarray, b: np.ndarray, length: float) -> np.ndarray:
    """Periodic squared-exponential correlation of angles ``a`` (n,) and ``b`` (k,)."""
    d = np.sin((a[:, None] - b[None, :]) / 2.0)
    out: np.ndarray = np.exp(-2.0 * d * d / (length * length))
    return out


@dataclass
class StatePosterior:
    """The payoff posterior over the candidates in one state."""

    mean: np.ndarray   # (C,)
    cov: np.ndarray    # (C, C)
    length: float      # the chosen length scale, rad

    @property
    def sd(self) -> np.ndarray:
        """Return the posterior sd per candidate."""
        sd: np.ndarray = np.sqrt(np.clip(np.diag(self.cov), 0.0, None))
        return sd


class Discovery:
    """Steps at candidate angles in, the incumbent and trial strategies out (module doc)."""

    def __init__(self, m: int, space: ReactionSpace,
                 max_trial_share: float = DEFAULT_TRIAL_SHARE,
                 zones: Optional[Sequence[int]] = None, records: bool = True,
                 mirrors: Optional[Sequence[Optional[int]]] = None) -> None:
        if not 0.0 <= max_trial_share <= 1.0:
            raise InputError('max_trial_share', max_trial_share, 'must be in [0, 1]')
        if zones is not None and len(zones) != m:
            raise InputError('zones', list(zones), f'must give each of the {m} states its zone')
        if mirrors is not None and (zones is None or len(mirrors) != m or any(
                j is not None and not (0 <= j < m and zones[j] != zones[i])
                for i, j in enumerate(mirrors))):
            raise InputError('mirrors', None if mirrors is None else list(mirrors),
                             f'must give each of the {m} states its mirror image in '
                             'another zone (or None), with zones')
        self.m, self.space = int(m), space
        #: each state's zone (all apart without ``zones``), and its mirror image
        self.zones: Tuple[int, ...] = tuple(range(self.m)) if zones is None else tuple(zones)
        self.mirrors: Tuple[Optional[int], ...] = (None,) * self.m if mirrors is None \
            else tuple(mirrors)
        #: the states that share a payoff process: those of one zone and of its mirror
        root = {z: z for z in self.zones}

        def find(z: int) -> int:
            while root[z] != z:
                z = root[z]
            return z
        for i, j in enumerate(self.mirrors):
            if j is not None:
                root[find(self.zones[i])] = find(self.zones[j])
        self.groups: List[List[int]] = [
            [k for k in range(self.m) if find(self.zones[k]) == r]
            for r in dict.fromkeys(find(z) for z in self.zones)]
        self.max_trial_share = float(max_trial_share)
        C = len(space)
        self.n = np.zeros((C, m))           # steps per candidate and state
        self.total = np.zeros((C, m))       # sum of their payoffs
        self.squares = np.zeros((C, m))     # sum of squared payoffs
        self.counts = np.zeros((C, m, m))   # next bump's state
        self.bumps = 0                      # steps learned
        self.trial_bumps = 0                # of those, trials
        self.outside = 0                    # turns outside the space, not learned
        #: per strategy (a candidate per state): [presentations, sum and sum of squares
        #: of their mean payoff per step]; none kept unless ``records`` (to compare)
        self.records: Dict[Tuple[int, ...], List[float]] = {}
        self.keeps_records = bool(records)
        #: posteriors and incumbent, until the next step
        self._beliefs: Dict[str, Any] = {}

    @classmethod
    def over(cls, states: Sequence[str], space: ReactionSpace,
             max_trial_share: float = DEFAULT_TRIAL_SHARE, records: bool = True
             ) -> 'Discovery':
        """
        Build discovery over named states: their zones, and with a context their mirrors.

        ``states`` are names (``left_bumper|short``): the contexts of a zone share one
        process, and with a context a zone shares with its mirror image
        (:func:`~bumper_mdp.mdp.context.shared_mirrors_of`).
        """
        return cls(len(states), space, max_trial_share, zones=zones_of(states),
                   records=records, mirrors=shared_mirrors_of(states))

    # -- learning -----------------------------------------------------------------------
    def learn_step(self, state: int, angle: float, payoff: float, next_state: Optional[int],
                   trial: bool = False) -> None:
        """Learn one step: a bump in ``state``, a turn of ``angle`` rad, its payoff."""
        c = self.space.nearest(angle)
        self.n[c, state] += 1
        self.total[c, state] += payoff
        self.squares[c, state] += payoff * payoff
        if next_state is not None:
            self.counts[c, state, next_state] += 1
        self.bumps += 1
        self.trial_bumps += bool(trial)
        self._beliefs = {}

    def learn(self, states: Sequence[int], turns: Sequence[float],
              step_payoffs: Sequence[Optional[float]],
              trial: Optional[Tuple[int, int]] = None,
              strategy: Optional[Sequence[int]] = None) -> int:
        """
        Learn a presentation's steps; return how many turns were outside the space.

        ``turns[n]`` rad in ``states[n]``, payoff ``step_payoffs[n]`` (a None step is
        skipped, and so is a turn farther than the space's ``tolerance`` from every
        candidate). ``trial``: ``(state,
        candidate)`` of the trial that was asked for; a step that ran it counts
        against the budget. ``strategy``: the candidate per state the whole
        presentation was driven with, if it was; it goes to that strategy's record
        when every step ran it. Checked first, so it is all or nothing.
        """
        steps = list(zip(states, turns, step_payoffs))
        if len(steps) != len(turns) or len(states) != len(turns) + 1:
            raise InputError('turns', len(turns), f'must have one per step '
                             f'({len(states) - 1})')
        for n, (i, a, y) in enumerate(steps):
            if not 0 <= i < self.m:
                raise InputError(f'states[{n}]', i, f'must be in 0..{self.m - 1}')
            if a is None or not math.isfinite(a):
                raise InputError(f'turns[{n}]', a, 'must be a finite angle')
            if y is not None and not math.isfinite(y):
                raise InputError(f'step_payoffs[{n}]', y, 'must be finite')
        if strategy is not None:
            strategy = tuple(int(c) for c in strategy)
            if len(strategy) != self.m or not all(0 <= c < len(self.space) for c in strategy):
                raise InputError('strategy', list(strategy), f'must be a candidate '
                                 f'(0..{len(self.space) - 1}) per state ({self.m})')
        outside, ran = 0, strategy is not None
        for n, (i, a, y) in enumerate(steps):
            c = self.space.candidate(a)
            ran = ran and strategy is not None and c == strategy[i]
            if c is None:
                outside += 1  # no turn of the space: nothing to learn of one
            elif y is not None:
                self.learn_step(i, a, y, states[n + 1], trial=(i, c) == trial)
        self.outside += outside
        ys = [y for y in step_payoffs if y is not None]
        if ran and strategy is not None and ys and self.keeps_records:
            # what it decided where it went: any strategy that decides so there would
            # have driven this presentation alike
            visited = set(states[:-1])
            self._record(tuple(c if i in visited else UNVISITED
                               for i, c in enumerate(strategy)), float(np.mean(ys)))
        return outside

    def _record(self, strategy: Tuple[int, ...], value: float) -> None:
        rec = self.records.setdefault(strategy, [0.0, 0.0, 0.0])
        rec[0] += 1
        rec[1] += value
        rec[2] += value * value
        if len(self.records) > MAX_RECORDS:
            least = min(self.records, key=lambda f: self.records[f][0])
            del self.records[least]
        self._beliefs = {}

    # -- beliefs ------------------------------------------------------------------------
    def noise(self) -> float:
        """Pooled variance of one step's payoff about its candidate's mean."""
        dof = float(np.sum(np.maximum(self.n - 1, 0)))
        if dof < 2:
            return max(1e-6, float(np.var(self.total / np.maximum(self.n, 1))) or 1.0)
        ss = self.squares - self.total ** 2 / np.maximum(self.n, 1)  # 0 where none
        return max(1e-9, float(np.sum(np.clip(ss, 0, None))) / dof)

    def posterior(self, state: int) -> StatePosterior:
        """Return the :class:`StatePosterior` of the payoffs in ``state``."""
        if 'posteriors' not in self._beliefs:
            noise = self.noise()
            posts: Dict[int, StatePosterior] = {}
            for group in self.groups:
                posts.update(self._group_posteriors(group, noise))
            self._beliefs['posteriors'] = [posts[i] for i in range(self.m)]
        post: StatePosterior = self._beliefs['posteriors'][state]
        return post

    def _group_posteriors(self, group: Sequence[int], noise: float
                          ) -> Dict[int, StatePosterior]:
        """
        Return the payoff posteriors of the states of one group (a zone's contexts).

        One Gaussian process over (angle, state): the correlation of two candidates in
        one zone is the angle kernel's, times ``rho`` between two of its contexts (1
        within one). A zone and its mirror image (``mirrors``) correlate as a turn of
        ``a`` in one and ``-a`` in the other, times ``rho_m`` (and ``rho`` between
        contexts that are not each other's image). The length scale, ``rho`` and
        ``rho_m`` are chosen by the marginal likelihood, so the states share what they
        learn as far as the data say they are alike. A group of one state is that
        state's own process.
        """
        x = np.array(self.space.angles)
        C, S = len(x), len(group)
        n = self.n[:, group].T.reshape(-1)          # (S * C,), state-major
        total = self.total[:, group].T.reshape(-1)
        seen = n > 0
        if not seen.any():
            return {i: StatePosterior(np.zeros(C), np.eye(C) * 1e6, LENGTH_SCALES[-1])
                    for i in group}
        ax = np.tile(x, S)                          # each point's angle
        st = np.repeat(np.array(group), C)          # and its state
        y = total[seen] / n[seen]
        mu = float(np.sum(total) / np.sum(n))
        spread = max(float(np.var(y)), noise / max(float(np.mean(n[seen])), 1.0), 1e-9)
        nd = noise / n[seen]
        zone = np.array(self.zones)[st]
        same_zone = zone[:, None] == zone[None, :]
        same = st[:, None] == st[None, :]
        mirror_of = np.array([-1 if self.mirrors[i] is None else self.mirrors[i] for i in st])
        mirror_zone = np.array([-1 if self.mirrors[i] is None else self.zones[self.mirrors[i]]
                                for i in st])
        across = mirror_zone[:, None] == zone[None, :]   # p's mirror zone is q's zone
        images = mirror_of[:, None] == st[None, :]       # q is p's own mirror image
        rhos = GROUP_CORRELATIONS if S > 1 else (0.0,)
        mirrored = MIRROR_CORRELATIONS if across.any() else (0.0,)
        best: Optional[Tuple[float, float, np.ndarray, np.ndarray, np.ndarray]] = None
        for length in LENGTH_SCALES:
            k_same, k_flip = _kernel(ax, ax, length), _kernel(ax, -ax, length)
            for rho in rhos:
                for rho_m in mirrored:
                    K_all = spread * np.where(same_zone, k_same * np.where(same, 1.0, rho), 0.0)
                    if rho_m:
                        K_all += spread * rho_m * np.where(
                            across, k_flip * np.where(images, 1.0, rho), 0.0)
                    K = K_all[np.ix_(seen, seen)] + np.diag(nd)
                    try:
                        L = np.linalg.cholesky(K + 1e-9 * np.eye(len(y)))
                    except np.linalg.LinAlgError:
                        continue
                    alpha = np.linalg.solve(L.T, np.linalg.solve(L, y - mu))
                    ll = float(-0.5 * (y - mu) @ alpha - np.sum(np.log(np.diag(L))))
                    if best is None or ll > best[0]:
                        best = (ll, length, K_all, L, alpha)
        assert best is not None  # no mirror, no context: always positive definite
        _, length, K_all, L, alpha = best
        out = {}
        for g, i in enumerate(group):
            rows = slice(g * C, (g + 1) * C)
            Ks = K_all[rows][:, seen]
            mean = mu + Ks @ alpha
            V = np.linalg.solve(L, Ks.T)
            cov = K_all[rows, rows] - V.T @ V
            out[i] = StatePosterior(mean, (cov + cov.T) / 2.0, length)
        return out

    def transitions(self, rng: Optional[np.random.Generator] = None) -> np.ndarray:
        """Mean transition rows (C, m, m), or one Dirichlet draw with ``rng``."""
        pooled = self.counts.sum(axis=0) + 1.0
        prior = pooled / pooled.sum(axis=1, keepdims=True)
        alpha = self.counts + prior[None]
        if rng is None:
            mean: np.ndarray = alpha / alpha.sum(axis=2, keepdims=True)
            return mean
        draw: np.ndarray = np.apply_along_axis(rng.dirichlet, 2, alpha)
        return draw

    def payoffs(self) -> np.ndarray:
        """Posterior mean payoff per candidate and state, (C, m)."""
        return np.stack([self.posterior(i).mean for i in range(self.m)], axis=1)

    def retired(self) -> np.ndarray:
        """Boolean (C, m): candidates clearly worse than the incumbent in that state."""
        inc = self.incumbent()
        out = np.zeros((len(self.space), self.m), bool)
        if inc is None:
            return out
        for i in range(self.m):
            post = self.posterior(i)
            lower = post.mean[inc[i]] - RETIRE_Z * post.sd[inc[i]]
            out[:, i] = post.mean + RETIRE_Z * post.sd < lower
        return out

    def incumbent(self) -> Optional[Tuple[int, ...]]:
        """0-based candidate per state, the best seen; None until each state has one."""
        if 'incumbent' not in self._beliefs:
            self._beliefs['incumbent'] = self._incumbent()
        inc: Optional[Tuple[int, ...]] = self._beliefs['incumbent']
        return inc

    def _incumbent(self) -> Optional[Tuple[int, ...]]:
        seen = self.n >= MIN_STEPS
        if not seen.any(axis=0).all():
            seen = self.n > 0
            if not seen.any(axis=0).all():
                return None
        best = self._optimum(self.payoffs(), self.transitions(), seen)
        if not self.records:
            return best
        # each record's decisions, the optimum's where the record went nowhere
        recorded = [tuple(b if c == UNVISITED else c for c, b in zip(key, best))
                    for key in self.records]
        return max(dict.fromkeys([best] + recorded), key=self.confirmed_value)

    def record_of(self, strategy: Sequence[int]) -> Optional[List[float]]:
        """
        Return the record of a strategy: [presentations, sum, sum of squares] (None: none).

        It pools every presentation run with decisions the strategy shares on all the
        states that presentation went to.
        """
        out = [0.0, 0.0, 0.0]
        for key, rec in self.records.items():
            if all(c == UNVISITED or c == s for c, s in zip(key, strategy)):
                out = [a + b for a, b in zip(out, rec)]
        return out if out[0] else None

    def record_noise(self) -> float:
        """Pooled variance of a presentation's mean payoff per step about its strategy's."""
        if 'record_noise' not in self._beliefs:  # one per incumbent: many values ask it
            self._beliefs['record_noise'] = self._record_noise()
        noise: float = self._beliefs['record_noise']
        return noise

    def _record_noise(self) -> float:
        dof = sum(r[0] - 1 for r in self.records.values() if r[0] > 1)
        if dof < 1:
            # no strategy driven twice yet: one step's noise over a presentation's steps
            per = self.bumps / max(sum(r[0] for r in self.records.values()), 1.0)
            return self.noise() / max(per, 1.0)
        ss = sum(r[2] - r[1] * r[1] / r[0] for r in self.records.values() if r[0] > 1)
        return max(1e-9, ss / dof)

    def confirmed_value(self, strategy: Sequence[int]) -> float:
        """
        Return a strategy's value per step: the chain's prediction updated by its record.

        The prediction is a prior of spread :data:`MODEL_MISFIT` of itself; each
        presentation of the record counts with :meth:`record_noise`.
        """
        prior = self.value(strategy)
        rec = self.record_of(strategy)
        if rec is None:
            return prior
        tau2 = max((MODEL_MISFIT * abs(prior)) ** 2, 1e-12)
        w = rec[0] / self.record_noise()
        return (prior / tau2 + w * rec[1] / rec[0]) / (1.0 / tau2 + w)

    def _optimum(self, r: np.ndarray, P: np.ndarray, allowed: np.ndarray) -> Tuple[int, ...]:
        low = r.min() - 1e3 * (abs(r).max() + 1.0)
        r = np.where(allowed, r, low)
        start = np.argmax(r, axis=0)
        return tuple(int(k) for k in policy_iteration(P, r, start).strategy)

    def value(self, strategy: Sequence[int]) -> float:
        """Posterior mean payoff per step of a candidate strategy."""
        return float(mean_payoff(self.transitions(), self.payoffs(), np.array(strategy)))

    def choose(self, rng: np.random.Generator, expected_bumps: float
               ) -> Tuple[Optional[Tuple[int, ...]], Optional[Tuple[int, int]]]:
        """
        Choose what to run next.

        Returns ``(strategy, trial)``: the candidate per state, and
        ``(state, candidate)`` of its one trial reaction (None: the incumbent).
        ``expected_bumps``: how many bumps the next run will likely take (for the
        budget).
        """
        inc = self.incumbent()
        if inc is None:
            return None, None
        budget = self.max_trial_share * (self.bumps + expected_bumps) - self.trial_bumps
        if budget < expected_bumps / self.m:
            return inc, None
        r = np.stack([rng.multivariate_normal(self.posterior(i).mean, self.posterior(i).cov,
                                              method='cholesky')
                      for i in range(self.m)], axis=1)
        P = self.transitions(rng)
        allowed = ~self.retired()
        for i in range(self.m):
            allowed[inc[i], i] = True
        sample = self._optimum(r, P, allowed)
        gains = [float(r[sample[i], i] - r[inc[i], i]) if sample[i] != inc[i] else -np.inf
                 for i in range(self.m)]
        i = int(np.argmax(gains))
        if not np.isfinite(gains[i]):
            return inc, None
        out = list(inc)
        out[i] = sample[i]
        return tuple(out), (i, sample[i])

    def angles(self, strategy: Sequence[int]) -> Tuple[float, ...]:
        """Return the turns (rad) of a candidate strategy, one per state."""
        return tuple(self.space.angles[c] for c in strategy)

    def summary(self) -> List[List[Tuple[float, int, float, float, bool]]]:
        """Per state: the candidates tried (angle, steps, mean payoff, sd) for people."""
        out: List[List[Tuple[float, int, float, float, bool]]] = []
        retired = self.retired()
        for i in range(self.m):
            post = self.posterior(i)
            out.append([(self.space.angles[c], int(self.n[c, i]), float(post.mean[c]),
                         float(post.sd[c]), bool(retired[c, i]))
                        for c in range(len(self.space)) if self.n[c, i] > 0])
        return out

    # -- snapshots ----------------------------------------------------------------------
    def to_dict(self) -> Dict[str, Any]:
        """Plain data: the space and what was learned at each candidate."""
        return {'angles': list(self.space.angles), 'n': self.n.tolist(),
                'total': self.total.tolist(), 'squares': self.squares.tolist(),
                'counts': self.counts.tolist(), 'bumps': self.bumps,
                'trial_bumps': self.trial_bumps, 'outside': self.outside,
                'records': [[list(f), *r] for f, r in self.records.items()]}

    def load(self, data: Any) -> 'Discovery':
        """Take what :meth:`to_dict` saved, for this same space; InputError if it does not fit."""
        C = len(self.space)
        if not isinstance(data, dict) or len(data.get('angles') or []) != C or any(
                not _same(a, b) for a, b in zip(data['angles'], self.space.angles)):
            raise InputError('discovery.angles', shown(data), 'was saved for another '
                             'reaction space')
        arrays: Dict[str, np.ndarray] = {}
        for name, shape in (('n', (C, self.m)), ('total', (C, self.m)),
                            ('squares', (C, self.m)), ('counts', (C, self.m, self.m))):
            try:
                a = np.array(data[name], float)
            except (KeyError, TypeError, ValueError):
                raise InputError(f'discovery.{name}', None, 'missing or not numbers') from None
            if a.shape != shape or not np.isfinite(a).all():
                raise InputError(f'discovery.{name}', f'shape {a.shape}',
                                 f'must be finite, of shape {shape}')
            if name != 'total' and (a < 0).any():
                raise InputError(f'discovery.{name}', float(a.min()), 'must be >= 0')
            arrays[name] = a
        counters: Dict[str, int] = {}
        for name in ('bumps', 'trial_bumps', 'outside'):
            v = data.get(name, 0)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 2 ** 53:
                raise InputError(f'discovery.{name}', v, 'must be a count (0..2**53)')
            counters[name] = v
        records = _records(data.get('records', []), self.m, C)
        self.n, self.total = arrays['n'], arrays['total']
        self.squares, self.counts = arrays['squares'], arrays['counts']
        self.bumps, self.trial_bumps = counters['bumps'], counters['trial_bumps']
        self.outside = counters['outside']
        self.records = records
        self._beliefs = {}
        return self


def _records(data: Any, m: int, C: int) -> Dict[Tuple[int, ...], List[float]]:
    """Check the records :meth:`Discovery.to_dict` saved; InputError naming the bad one."""
    if not isinstance(data, list) or len(data) > MAX_RECORDS:
        raise InputError('discovery.records', shown(data), f'must be a list of at most '
                         f'{MAX_RECORDS}')
    out: Dict[Tuple[int, ...], List[float]] = {}
    for n, rec in enumerate(data):
        ok = isinstance(rec, list) and len(rec) == 4 and isinstance(rec[0], list) and \
            len(rec[0]) == m and all(isinstance(c, int) and not isinstance(c, bool) and
                                     UNVISITED <= c < C for c in rec[0]) and \
            all(isinstance(v, (int, float)) and not isinstance(v, bool) and
                math.isfinite(v) for v in rec[1:]) and rec[1] >= 1 and rec[3] >= 0
        if not ok:
            raise InputError(f'discovery.records[{n}]', shown(rec), f'must be [a candidate '
                             f'per state ({m}; {UNVISITED}: not gone to), presentations '
                             f'>= 1, sum, sum of squares]')
        out[tuple(rec[0])] = [float(v) for v in rec[1:]]
    return out


class AngleFamily:
    """
    A controlled Markov chain over the turn angle: a model whose decisions have turns.

    The chain at any turn is the linear interpolation, on the circle, of the two
    decisions whose turns bracket it (``P`` and ``R`` alike, so rows stay
    probabilities): a model family with a continuous parameter, to test discovery
    offline.
    """

    def __init__(self, model: ControlledMarkovChain) -> None:
        if model.turn_angles is None:
            raise InputError('turn_angles', None, 'the model must give each decision its '
                             'turn (rad) to be a family over the angle')
        self.model = model
        order = np.argsort(model.turn_angles)
        self.anchors = np.array(model.turn_angles)[order]
        self.P, self.R = model.P[order], model.R[order]

    def at(self, angle: float, state: int) -> Tuple[np.ndarray, np.ndarray]:
        """Return ``(P row, R row)`` of a turn of ``angle`` rad in ``state``."""
        a = self.anchors
        x = wrap_angle(angle - a[0]) % (2 * math.pi) + a[0]  # in [a0, a0 + 2 pi)
        hi = int(np.searchsorted(a, x, side='right'))
        lo = hi - 1
        lo_a = a[lo]
        if hi == len(a):  # past the last anchor: towards the first, once round
            hi, hi_a = 0, a[0] + 2 * math.pi
        else:
            hi_a = a[hi]
        w = 0.0 if hi_a == lo_a else (x - lo_a) / (hi_a - lo_a)
        P = (1 - w) * self.P[lo, state] + w * self.P[hi, state]
        R = (1 - w) * self.R[lo, state] + w * self.R[hi, state]
        return P, R

    def chain(self, angles: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
        """Return ``(P, r)`` over the candidate turns ``angles``: shapes (C, m, m), (C, m)."""
        m = self.model.m
        P = np.empty((len(angles), m, m))
        r = np.empty((len(angles), m))
        for c, a in enumerate(angles):
            for i in range(m):
                P[c, i], R = self.at(a, i)
                r[c, i] = P[c, i] @ R
        return P, r

    def value(self, strategy_angles: Sequence[float]) -> float:
        """Return the mean payoff per step of running a turn per state."""
        rows = [self.at(a, i) for i, a in enumerate(strategy_angles)]
        Pf = np.array([P for P, _ in rows])
        rf = np.array([P @ R for P, R in rows])
        return float(stationary_distribution(Pf) @ rf)

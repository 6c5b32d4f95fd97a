"""
Inverse problem: estimate P and the payoffs from the operator's presentations.

Stage 1: per presentation, decision frequencies per state and the closest pure
strategy. Stage 2: transition counts with a prior. Stage 3: recursive least squares
of each presentation's total payoff on its counts. See ``shared/notes/method.md``.
"""

from dataclasses import dataclass

import numpy as np

from bumper_mdp.core.direct import solve
from bumper_mdp.core.errors import InputError
from bumper_mdp.core.rls import RecursiveLeastSquares

REGRESSORS = ('auto', 'transitions', 'paper')
DEFAULT_REGRESSOR = 'auto'
#: ``auto`` takes the transitions regressor up to this many unknowns (m*m*K), the
#: paper's above: the transitions covariance has (m*m*K)**2 entries (1.25 GB and
#: seconds per update at m=50, K=5) and that many unknowns need far more teaching.
AUTO_TRANSITIONS_LIMIT = 1024
CHECKPOINT_FORMAT = 'bumper_mdp.estimator/1'


@dataclass(frozen=True)
class Presentation:
    """
    One teaching session: ``decisions[n]`` taken in ``states[n]`` led to ``states[n+1]``.

    States and decisions are 0-based indices; ``payoff`` is the session's total.
    """

    states: tuple
    decisions: tuple
    payoff: float

    def check(self, m, K):
        """Raise InputError naming the field if this does not fit m states, K decisions."""
        if len(self.states) != len(self.decisions) + 1:
            raise InputError('states', len(self.states), 'must have one entry more than '
                             f'decisions ({len(self.decisions)})')
        if not self.decisions:
            raise InputError('decisions', [], 'must not be empty')
        for field, values, n in (('states', self.states, m), ('decisions', self.decisions, K)):
            for idx, v in enumerate(values):
                if not (isinstance(v, (int, np.integer)) and 0 <= v < n):
                    raise InputError(f'{field}[{idx}]', v, f'must be an index in 0..{n - 1}')
        if not np.isfinite(self.payoff):
            raise InputError('payoff', self.payoff, 'must be a finite number')
        return self


def decision_frequencies(p, m, K):
    """Stage 1: ``freq[i, k]``, the share of visits to state i where k was decided."""
    counts = np.zeros((m, K))
    np.add.at(counts, (np.asarray(p.states[:-1]), np.asarray(p.decisions)), 1.0)
    visits = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(visits > 0, counts / np.maximum(visits, 1), np.nan)


def closest_pure_strategy(freq):
    """Per-state majority decision; -1 for a state the presentation never visited."""
    out = np.full(freq.shape[0], -1, dtype=int)
    seen = ~np.isnan(freq).all(axis=1)
    out[seen] = np.argmax(freq[seen], axis=1)
    return out


def transition_counts(p, m, K):
    """``n[k, i, j]``: how often decision k in state i led to state j in ``p``."""
    n = np.zeros((K, m, m))
    s = np.asarray(p.states)
    np.add.at(n, (np.asarray(p.decisions), s[:-1], s[1:]), 1.0)
    return n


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
    """

    def __init__(self, m, K, regressor=DEFAULT_REGRESSOR, forgetting=1.0, prior=1.0,
                 initial_covariance=1e4):
        if regressor not in REGRESSORS:
            raise InputError('regressor', regressor, f'must be one of {list(REGRESSORS)}')
        if not 0.0 < forgetting <= 1.0:
            raise InputError('forgetting', forgetting, 'must be in (0, 1]')
        if not prior > 0.0:
            raise InputError('prior', prior, 'must be > 0 so unvisited rows are defined')
        self.m, self.K = int(m), int(K)
        if regressor == 'auto':
            regressor = 'transitions' if self.m * self.m * self.K <= AUTO_TRANSITIONS_LIMIT \
                else 'paper'
        self.regressor = regressor
        self.forgetting = float(forgetting)
        self.prior = float(prior)
        n = self.K * self.m * (self.m if regressor == 'transitions' else 1)
        self.rls = RecursiveLeastSquares(n, forgetting, initial_covariance)
        self.counts = np.zeros((self.K, self.m, self.m))
        self.presentations = 0
        self.strategies = []  # stage 1: closest pure strategy per presentation
        self.frequencies = []  # stage 1: freq[i][k] per presentation
        self.payoffs = []     # each presentation's total payoff
        self.steps = []       # each presentation's number of decisions

    # -- updates -------------------------------------------------------------------------
    def update(self, p):
        """Take one presentation (validated first: a bad one changes nothing)."""
        p.check(self.m, self.K)
        if self.rls.updates == 0:
            # Uninformative prior on the right scale: every unknown starts at the first
            # presentation's mean payoff per step, not at 0 (which would rank every
            # pair not yet demonstrated as worthless). Both regressors' unknowns are
            # per-step payoffs.
            self.rls.theta[:] = p.payoff / len(p.decisions)
        n = transition_counts(p, self.m, self.K)
        x = n.ravel() if self.regressor == 'transitions' else n.sum(axis=2).ravel()
        self.rls.update(x, p.payoff)
        self.counts *= self.forgetting
        self.counts += n
        freq = decision_frequencies(p, self.m, self.K)
        self.strategies.append(closest_pure_strategy(freq).tolist())
        # real operators mix: keep how much (None for a state not visited)
        self.frequencies.append([None if np.isnan(row).any() else row.tolist()
                                 for row in freq])
        self.payoffs.append(float(p.payoff))
        self.steps.append(len(p.decisions))
        self.presentations += 1

    # -- estimates -----------------------------------------------------------------------
    @property
    def visits(self):
        """``visits[k, i]``: (forgetting-weighted) number of times k was decided in i."""
        return self.counts.sum(axis=2)

    @property
    def visited(self):
        """``visited[k, i]``: whether decision k was ever taken in state i."""
        return self.visits > 0

    @property
    def P_hat(self):
        """Stage 2: normalised counts with the prior; unvisited rows are uniform."""
        a = self.counts + self.prior / self.m
        return a / a.sum(axis=2, keepdims=True)

    @property
    def R_hat(self):
        """Per-transition payoffs (transitions regressor only), shape (K, m, m)."""
        if self.regressor != 'transitions':
            raise InputError('regressor', self.regressor, 'has no per-transition payoffs')
        return self.rls.theta.reshape(self.K, self.m, self.m)

    @property
    def r_hat(self):
        """Return the expected one-step payoff estimates ``r_hat[k, i]``, (K, m)."""
        if self.regressor == 'transitions':
            return np.einsum('kij,kij->ki', self.P_hat, self.R_hat)
        return self.rls.theta.reshape(self.K, self.m).copy()

    @property
    def covariance_trace(self):
        """Trace of the RLS covariance: how uncertain the payoff estimates still are."""
        return float(np.trace(self.rls.C))

    def unvisited(self):
        """0-based (state, decision) pairs never seen; the learner cannot rank them."""
        return [(i, k) for i in range(self.m) for k in range(self.K) if not self.visited[k, i]]

    def identifiable(self):
        """Whether every (state, decision) pair was seen, so all strategies can be ranked."""
        return self.presentations > 0 and bool(self.visited.all())

    def solve(self, method='policy-iteration'):
        """Direct problem on the estimates; MultichainError if P_hat is multichain."""
        return solve(self.P_hat, self.r_hat, method)

    def best_demonstrated(self):
        """Naive baseline: the demonstrated strategy with the best mean payoff per step."""
        scores = {}
        for f, v, n in zip(self.strategies, self.payoffs, self.steps):
            scores.setdefault(tuple(f), []).append(v / n)
        return max(scores, key=lambda f: np.mean(scores[f])) if scores else None

    # -- persistence ---------------------------------------------------------------------
    def to_dict(self):
        """Whole state as plain data (JSON-ready)."""
        return {'format': CHECKPOINT_FORMAT, 'm': self.m, 'K': self.K,
                'regressor': self.regressor, 'forgetting': self.forgetting,
                'prior': self.prior, 'rls': self.rls.to_dict(),
                'counts': self.counts.tolist(), 'presentations': self.presentations,
                'strategies': self.strategies, 'frequencies': self.frequencies,
                'payoffs': self.payoffs, 'steps': self.steps}

    @classmethod
    def from_dict(cls, data):
        """Inverse of :meth:`to_dict`; InputError naming the field if it does not fit."""
        if not isinstance(data, dict) or data.get('format') != CHECKPOINT_FORMAT:
            raise InputError('format', data.get('format') if isinstance(data, dict) else data,
                             f'not a {CHECKPOINT_FORMAT} checkpoint')
        try:
            est = cls(data['m'], data['K'], data['regressor'], data['forgetting'],
                      data['prior'])
            est.rls = RecursiveLeastSquares.from_dict(data['rls'])
            est.counts = np.array(data['counts'], float).reshape(est.K, est.m, est.m)
            est.presentations = int(data['presentations'])
            est.strategies = [list(map(int, f)) for f in data['strategies']]
            est.frequencies = list(data.get('frequencies', []))
            est.payoffs = [float(v) for v in data['payoffs']]
            est.steps = [int(n) for n in data['steps']]
        except (KeyError, TypeError, ValueError) as e:
            raise InputError('checkpoint', str(e), 'missing or malformed field') from None
        if est.rls.n != est.K * est.m * (est.m if est.regressor == 'transitions' else 1):
            raise InputError('rls.n', est.rls.n, 'does not match m, K and regressor')
        return est


def learn(presentations, m, K, **kwargs):
    """Run the three stages over ``presentations``; returns the estimator."""
    est = OnlineEstimator(m, K, **kwargs)
    for p in presentations:
        est.update(p)
    return est

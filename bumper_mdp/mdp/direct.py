"""
Direct problem: the strategy with the highest steady-state mean payoff.

A stationary pure strategy ``f`` is an int array of length m with 0-based decisions.
``P^f`` takes row ``i`` from ``P[f[i]]`` and ``r^f_i = r[f[i], i]``;
``V^f = sum_i pi_i r^f_i`` where ``pi`` is the stationary distribution of ``P^f``.
"""

from dataclasses import dataclass, field
import itertools
from typing import Any, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from bumper_mdp.io.errors import InputError, MultichainError

Array = NDArray[np.floating[Any]]
IntArray = NDArray[np.int_]
StrategyLike = Union[Sequence[int], NDArray[Any]]

BRUTE_FORCE_LIMIT = 1_000_000
#: policy evaluation tries GMRES (with a residual check) from this many states on
ITERATIVE_FROM = 200


#: Up to this many states the classes come from a dense reachability matrix (numpy);
#: above, from scipy's sparse graph search (imported then: it takes half a second,
#: which every node start paid).
DENSE_CLASSES_UP_TO = 256


def closed_classes(P: Array, tol: float = 0.0) -> List[List[int]]:
    """Return the closed communicating classes of a stochastic matrix."""
    m = P.shape[0]
    if m <= DENSE_CLASSES_UP_TO:
        reach = (P > tol) | np.eye(m, dtype=bool)
        for _ in range(max(1, int(np.ceil(np.log2(max(m, 2)))))):
            reach = (reach.astype(np.int64) @ reach.astype(np.int64)) > 0
        same = reach & reach.T
        out, done = [], np.zeros(m, dtype=bool)
        for i in range(m):
            if done[i]:
                continue
            members = same[i]
            done |= members
            if not (reach[i] & ~members).any():  # nothing outside is reachable
                out.append(np.flatnonzero(members).tolist())
        return out
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components
    graph = csr_matrix(P > tol)
    n, labels = connected_components(graph, directed=True, connection='strong')
    if n == 1:
        return [list(range(m))]
    # A class is closed when no edge leaves it.
    rows, cols = graph.nonzero()
    leaving = labels[rows] != labels[cols]
    open_classes = set(labels[rows[leaving]].tolist())
    return [np.flatnonzero(labels == c).tolist() for c in range(n) if c not in open_classes]


def check_unichain(P: Array, strategy: Optional[StrategyLike] = None) -> None:
    """Raise MultichainError unless ``P`` has exactly one closed class."""
    # Fast path: a state every row reaches in one step lies in the only closed class.
    if (P > 0).all(axis=0).any():
        return
    classes = closed_classes(P)
    if len(classes) > 1:
        raise MultichainError(strategy if strategy is not None else [], classes)


def strategy_chain(P: Array, r: Array, strategy: StrategyLike) -> Tuple[Array, Array]:
    """``(P^f, r^f)`` for a strategy: row i of each from decision ``strategy[i]``."""
    idx = np.arange(P.shape[1])
    f = np.asarray(strategy, dtype=int)
    return P[f, idx, :], r[f, idx]


def stationary_distribution(Pf: Array, strategy: Optional[StrategyLike] = None) -> Array:
    """
    Return the unique stationary distribution of ``Pf``.

    Raises MultichainError if it is not unique.

    Works for periodic chains (it solves the balance equations directly rather than
    iterating the chain) and for chains with transient states.
    """
    check_unichain(Pf, strategy)
    m = Pf.shape[0]
    A = Pf.T - np.eye(m)
    A[0, :] = 1.0
    b = np.zeros(m)
    b[0] = 1.0
    pi = np.linalg.solve(A, b)
    pi[np.abs(pi) < 1e-15] = 0.0
    return pi


def mean_payoff(model_or_P: Any, r_or_strategy: Any,
                strategy: Optional[StrategyLike] = None) -> float:
    """
    Steady-state mean one-step payoff ``V^f``.

    Call as ``mean_payoff(model, f)`` or ``mean_payoff(P, r, f)`` with arrays.
    """
    if strategy is None:
        P, r, strategy = model_or_P.P, model_or_P.r, r_or_strategy
    else:
        P, r = model_or_P, r_or_strategy
    Pf, rf = strategy_chain(P, r, strategy)
    return float(stationary_distribution(Pf, strategy) @ rf)


def all_strategies(m: int, K: int) -> Iterator[Tuple[int, ...]]:
    """Every pure strategy in the paper's order: (1,1), (1,2), (2,1), (2,2), ..."""
    return itertools.product(range(K), repeat=m)


@dataclass
class Solution:
    """The optimum of the direct problem, and how it was found."""

    strategy: IntArray
    mean_payoff: float
    method: str
    iterations: int = 0
    # brute force only: (strategy tuple, V or None if multichain) for every strategy
    table: List[Tuple[Tuple[int, ...], Optional[float]]] = field(default_factory=list)
    multichain: List[MultichainError] = field(default_factory=list)


def brute_force(P: Array, r: Array) -> Solution:
    """
    Evaluate all ``K**m`` strategies (the paper's method and the reference).

    Strategies whose chain has several closed classes get ``V = None`` and are listed
    in ``Solution.multichain``; the optimum is taken over the others.
    """
    K, m = r.shape
    if K ** m > BRUTE_FORCE_LIMIT:
        raise InputError('method', 'brute', f'K**m = {K}**{m} strategies is over '
                         f'{BRUTE_FORCE_LIMIT:,}; use policy-iteration')
    table: List[Tuple[Tuple[int, ...], Optional[float]]] = []
    multichain: List[MultichainError] = []
    best, best_v = None, -np.inf
    for f in all_strategies(m, K):
        try:
            v = mean_payoff(P, r, f)
        except MultichainError as e:
            table.append((f, None))
            multichain.append(e)
            continue
        table.append((f, v))
        if v > best_v + 1e-12:
            best, best_v = f, v
    if best is None:
        raise multichain[0]
    return Solution(np.array(best), best_v, 'brute', len(table), table, multichain)


def evaluate(Pf: Array, rf: Array, strategy: Optional[StrategyLike] = None,
             ref: int = 0) -> Tuple[float, Array]:
    """
    Average-reward evaluation: gain ``g`` and bias ``h`` with ``h[ref] = 0``.

    Solves ``g + h_i = rf_i + sum_j Pf_ij h_j``. The system is singular exactly when
    the chain has several closed classes; that is reported as MultichainError.
    """
    check_unichain(Pf, strategy)
    m = Pf.shape[0]
    A = -Pf  # a fresh array: I - Pf built in place
    A[np.diag_indices(m)] += 1.0
    A[:, ref] = 1.0  # column of h[ref] (known to be 0) now carries g
    x = None
    if m >= ITERATIVE_FROM:
        # GMRES needs a few matrix-vector products where LU needs m**3/3 flops; its
        # answer is kept only if the residual is at round-off level.
        from scipy.sparse.linalg import gmres
        x, info = gmres(A, rf, rtol=1e-13, atol=0.0, restart=60, maxiter=10)
        scale = max(1.0, float(np.linalg.norm(rf)))
        if info != 0 or not np.isfinite(x).all() or \
                np.linalg.norm(A @ x - rf) > 1e-10 * scale:
            x = None
    if x is None:
        x = np.linalg.solve(A, rf)
    g = x[ref]
    h = x.copy()
    h[ref] = 0.0
    return float(g), h


#: Policy improvement keeps the current decision unless another is better by more
#: than this share of the payoff scale (``max(1, max |r|)``), so it cannot cycle
#: between ties. The one rule of both policy iterations below.
TIE_TOLERANCE = 1e-9


def policy_iteration(P: Array, r: Array, start: Optional[StrategyLike] = None,
                     max_iter: int = 1000, tol: float = TIE_TOLERANCE) -> Solution:
    """
    Howard's policy iteration for the average-reward criterion (unichain).

    Improvement keeps the current decision unless another is better by more than
    ``tol`` (relative to the payoff scale), so it cannot cycle between ties.
    :func:`policy_iteration_many` is the same on many chains at once.
    """
    K, m = r.shape
    # Greedy on the one-step payoff is a good first guess.
    f = np.argmax(r, axis=0) if start is None else np.array(start, dtype=int)
    idx = np.arange(m)
    scale = tol * max(1.0, float(np.max(np.abs(r))))
    for it in range(1, max_iter + 1):
        Pf, rf = P[f, idx, :], r[f, idx]
        g, h = evaluate(Pf, rf, f)
        q = r + P @ h  # (K, m): r[k, i] + sum_j P[k, i, j] h[j]
        best = np.argmax(q, axis=0)
        improve = q[best, idx] > q[f, idx] + scale
        if not improve.any():
            return Solution(f.copy(), g, 'policy-iteration', it)
        f = np.where(improve, best, f)
    raise RuntimeError(f'policy iteration did not converge in {max_iter} iterations')


def evaluate_many(P: Array, r: Array, f: IntArray) -> Tuple[Array, Array]:
    """
    Gains and biases of strategies ``f`` (n, m) in chains ``P`` (n, K, m, m), ``r`` (n, K, m).

    :func:`evaluate` on each at once (``h_0 = 0``), without the unichain check: the
    chains it is given (posterior samples, Dirichlet-drawn) have no zero entry.
    """
    n, m = f.shape
    s, i = np.arange(n)[:, None], np.arange(m)[None, :]
    Pf, rf = P[s, f, i, :], r[s, f, i]
    A = np.empty((n, m, m))
    A[:, :, 0] = 1.0
    A[:, :, 1:] = (np.eye(m)[None] - Pf)[:, :, 1:]
    x = np.linalg.solve(A, rf[:, :, None])[:, :, 0]
    h = np.concatenate([np.zeros((n, 1)), x[:, 1:]], axis=1)
    return x[:, 0], h


def policy_iteration_many(P: Array, r: Array, start: StrategyLike, max_iter: int = 100,
                          tol: float = TIE_TOLERANCE) -> IntArray:
    """Each chain's optimal strategy, by :func:`policy_iteration`'s rule on all at once."""
    n, K, m, _ = P.shape
    f = np.broadcast_to(np.asarray(start, dtype=int), (n, m)).copy()
    scale = tol * np.maximum(1.0, np.abs(r).max(axis=(1, 2)))[:, None]
    for _ in range(max_iter):
        _, h = evaluate_many(P, r, f)
        q = r + np.einsum('skij,sj->ski', P, h)
        best = q.max(axis=1)
        current = np.take_along_axis(q, f[:, None, :], axis=1)[:, 0, :]
        better = best > current + scale
        if not better.any():
            return f
        f = np.where(better, q.argmax(axis=1), f)
    return f


#: The direct problem's solvers, by name.
METHODS = ('policy-iteration', 'brute')


def solve(P: Array, r: Array, method: str = 'policy-iteration') -> Solution:
    """Solve the direct problem by ``brute`` force or ``policy-iteration``."""
    if method == 'brute':
        return brute_force(P, r)
    if method == 'policy-iteration':
        return policy_iteration(P, r)
    raise InputError('method', method, f'must be one of {list(METHODS)}')

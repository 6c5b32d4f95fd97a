"""Recursive least squares with a forgetting factor and a bounded covariance."""

from typing import Any, Dict, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.floating[Any]]


class RecursiveLeastSquares:
    """
    Estimate ``theta`` in ``y = x^T theta + noise`` one observation at a time.

    ``g = C x / (lam + x^T C x)``, ``theta += g (y - x^T theta)``,
    ``C = (C - g x^T C) / lam``. ``lam = 1`` never forgets; ``lam < 1`` follows
    drift. ``C`` is kept symmetric, and no variance ``C[i, i]`` may exceed
    ``max_variance`` (default: the initial one): with ``lam < 1`` and directions that
    are never excited, ``C`` would otherwise grow as ``lam**-q`` (wind-up) and the
    next excitation would throw ``theta`` far off. The bound scales the row and
    column of a wound-up unknown (``C <- D C D``, D diagonal), which keeps ``C``
    positive definite and leaves the well-excited directions alone.

    ``C`` is the covariance in units of the noise variance: the posterior of
    ``theta`` is about ``N(theta, s2 C)`` and a prediction's variance
    ``s2 (1 + x^T C x / lam)``.
    """

    def __init__(self, n: int, forgetting: float = 1.0, initial_covariance: float = 1e4,
                 theta0: Optional[ArrayLike] = None,
                 max_variance: Optional[float] = None) -> None:
        if not 0.0 < forgetting <= 1.0:
            raise ValueError(f'forgetting: must be in (0, 1] (got {forgetting!r})')
        if not initial_covariance > 0.0:
            raise ValueError(f'initial_covariance: must be > 0 (got {initial_covariance!r})')
        self.n = int(n)
        self.forgetting = float(forgetting)
        self.theta: Array = np.zeros(self.n) if theta0 is None else np.array(theta0, float)
        self.C: Array = np.eye(self.n) * float(initial_covariance)
        self.max_variance = float(initial_covariance if max_variance is None
                                  else max_variance)
        self.updates = 0

    def innovation(self, x: ArrayLike, y: float) -> Tuple[float, float]:
        """``(e, s)``: prediction error of ``y`` and its variance factor ``1 + x'Cx/lam``."""
        x = np.asarray(x, float)
        nz = np.flatnonzero(x)
        e = float(y) - float(x[nz] @ self.theta[nz])
        s = 1.0 + float(x[nz] @ self.C[np.ix_(nz, nz)] @ x[nz]) / self.forgetting
        return e, s

    def proposal(self, x: ArrayLike, y: float) -> Tuple[Array, Array, float]:
        """``(theta, C, e)`` after taking ``(x, y)``, without changing this estimator."""
        x = np.asarray(x, float)
        nz = np.flatnonzero(x)  # regressors are sparse counts: use only the columns touched
        Cx = self.C[:, nz] @ x[nz]
        denom = self.forgetting + float(x[nz] @ Cx[nz])
        g = Cx / denom
        err = float(y) - float(x[nz] @ self.theta[nz])
        theta = self.theta + g * err
        C = self.C - np.outer(g, Cx)
        return theta, self._bounded(C), err

    def block_proposal(self, X: ArrayLike,
                       y: ArrayLike) -> Tuple[Array, Array, Array, Array]:
        """
        ``(theta, C, e, S)`` after taking the rows of ``X`` (r, n) with ``y`` (r,) at once.

        One forgetting step for the block, as for one observation:
        ``S = lam I + X C X'``, ``G = C X' S^-1``, ``theta += G (y - X theta)``,
        ``C = (C - G X C) / lam``. ``e`` is the block's prediction error and ``S / lam``
        its variance factor (in units of the noise variance). Nothing is changed.
        """
        X, y = np.atleast_2d(np.asarray(X, float)), np.asarray(y, float).reshape(-1)
        nz = np.flatnonzero(np.abs(X).sum(axis=0))  # the columns the block touches
        Xn = X[:, nz]
        XC = Xn @ self.C[nz, :]                      # (r, n)
        S = self.forgetting * np.eye(len(y)) + XC[:, nz] @ Xn.T
        err = y - Xn @ self.theta[nz]
        G = np.linalg.solve(S, XC).T                 # C X' S^-1, (n, r); S is symmetric
        theta = self.theta + G @ err
        C = self.C - G @ XC
        return theta, self._bounded(C), err, S

    def _bounded(self, C: Array) -> Array:
        """Forget, symmetrise and bound the variances of a proposed covariance."""
        if self.forgetting < 1.0:
            C /= self.forgetting
        C += C.T
        C *= 0.5
        var = np.diag(C)
        wound = var > self.max_variance
        if wound.any():
            d = np.ones(self.n)
            d[wound] = np.sqrt(self.max_variance / var[wound])
            C *= d[:, None]
            C *= d[None, :]
        return C

    def commit(self, theta: Array, C: Array) -> None:
        """Take a proposal."""
        self.theta, self.C = theta, C
        self.updates += 1

    def update(self, x: ArrayLike, y: float) -> float:
        """Take one observation; returns the prediction error before the update."""
        theta, C, err = self.proposal(x, y)
        self.commit(theta, C)
        return err

    def widen(self) -> None:
        """Forget what the data said about ``theta`` (keep it as the prior mean)."""
        self.C = np.eye(self.n) * self.max_variance

    def to_dict(self) -> Dict[str, Any]:
        """Whole state as plain data."""
        return {'n': self.n, 'forgetting': self.forgetting, 'theta': self.theta.tolist(),
                'C': self.C.tolist(), 'max_variance': self.max_variance, 'updates': self.updates}

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> 'RecursiveLeastSquares':
        """Inverse of :meth:`to_dict`."""
        rls = cls(data['n'], data['forgetting'], max_variance=data['max_variance'])
        rls.theta = np.array(data['theta'], float).reshape(rls.n)
        rls.C = np.array(data['C'], float).reshape(rls.n, rls.n)
        rls.updates = int(data['updates'])
        return rls

"""Recursive least squares with a forgetting factor and a bounded covariance."""

import numpy as np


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
    """

    def __init__(self, n, forgetting=1.0, initial_covariance=1e4, theta0=None,
                 max_variance=None):
        if not 0.0 < forgetting <= 1.0:
            raise ValueError(f'forgetting: must be in (0, 1] (got {forgetting!r})')
        if not initial_covariance > 0.0:
            raise ValueError(f'initial_covariance: must be > 0 (got {initial_covariance!r})')
        self.n = int(n)
        self.forgetting = float(forgetting)
        self.theta = np.zeros(self.n) if theta0 is None else np.array(theta0, float)
        self.C = np.eye(self.n) * float(initial_covariance)
        self.max_variance = float(initial_covariance if max_variance is None
                                  else max_variance)
        self.updates = 0

    def update(self, x, y):
        """Take one observation; returns the prediction error before the update."""
        x = np.asarray(x, float)
        nz = np.flatnonzero(x)  # regressors are sparse counts: use only the columns touched
        Cx = self.C[:, nz] @ x[nz]
        denom = self.forgetting + float(x[nz] @ Cx[nz])
        g = Cx / denom
        err = float(y) - float(x[nz] @ self.theta[nz])
        self.theta += g * err
        self.C -= np.outer(g, Cx)
        if self.forgetting < 1.0:
            self.C /= self.forgetting
        self.C += self.C.T
        self.C *= 0.5
        var = np.diag(self.C)
        wound = var > self.max_variance
        if wound.any():
            d = np.ones(self.n)
            d[wound] = np.sqrt(self.max_variance / var[wound])
            self.C *= d[:, None]
            self.C *= d[None, :]
        self.updates += 1
        return err

    def to_dict(self):
        """Whole state as plain data."""
        return {'n': self.n, 'forgetting': self.forgetting, 'theta': self.theta.tolist(),
                'C': self.C.tolist(), 'max_variance': self.max_variance, 'updates': self.updates}

    @classmethod
    def from_dict(cls, data):
        """Inverse of :meth:`to_dict`."""
        rls = cls(data['n'], data['forgetting'], max_variance=data['max_variance'])
        rls.theta = np.array(data['theta'], float).reshape(rls.n)
        rls.C = np.array(data['C'], float).reshape(rls.n, rls.n)
        rls.updates = int(data['updates'])
        return rls

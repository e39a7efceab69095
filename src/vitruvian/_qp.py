"""Dense convex QPs for the SQP solvers, warm-started from the previous active set.

.. code-block:: text

   minimise    ½ dᵀ G d + gᵀ d
   subject to  d_lo ≤ d ≤ d_up,    b_lo ≤ A d ≤ b_up   (rows marked ``equality``: b_lo = b_up)

solved by DAQP (Arnström, Bemporad & Axehill 2022, a dual active-set method). Along an SQP the
active set changes little from one iteration to the next, so each QP starts from the last
one's active set and takes a handful of active-set steps instead of hundreds; a stale active
set that makes DAQP fail is dropped and the QP solved cold.
"""

from __future__ import annotations

import numpy as np

try:
    import daqp
except ImportError:  # pragma: no cover - daqp is a core dependency
    daqp = None

_ACTIVE, _LOWER, _IMMUTABLE = 1, 2, 4
_INFINITY = 1e30


class WarmStartedQP:
    """A sequence of QPs of one shape (``n`` variables, ``equality.size`` general rows).

    Args:
        n: Number of variables (each with simple bounds).
        equality: (m,) bool, the general rows that are equalities.
    """

    available = daqp is not None

    def __init__(self, n: int, equality: np.ndarray) -> None:
        self.n = int(n)
        equality = np.asarray(equality, dtype=bool)
        self._cold = np.zeros(self.n + equality.size, dtype=np.intc)
        self._cold[self.n:][equality] = _ACTIVE | _IMMUTABLE
        self._rows_free = np.concatenate([np.ones(self.n, bool), ~equality])
        self._sense = self._cold.copy()

    def reset(self) -> None:
        """Forget the remembered active set (the next QP is solved cold)."""
        self._sense = self._cold.copy()

    def solve(self, G: np.ndarray, grad: np.ndarray, A: np.ndarray, b_lo: np.ndarray,
              b_up: np.ndarray, d_lo: np.ndarray, d_up: np.ndarray):
        """The step ``d`` and the multipliers of the general rows, or None if infeasible.

        The multipliers λ satisfy G d + g + Aᵀλ + μ = 0 (μ those of the bounds): λ > 0 where
        the upper side is active, λ < 0 where the lower side is. Infinite sides are allowed.
        """
        bu = np.concatenate([d_up, np.where(np.isfinite(b_up), b_up, _INFINITY)])
        bl = np.concatenate([d_lo, np.where(np.isfinite(b_lo), b_lo, -_INFINITY)])
        A = np.ascontiguousarray(A, dtype=float)
        sense = self._sense.copy()
        d, _, flag, info = daqp.solve(G, grad, A, bu, bl, sense)
        if flag < 0 and np.any(self._sense != self._cold):        # stale: solve cold
            sense = self._cold.copy()
            d, _, flag, info = daqp.solve(G, grad, A, bu, bl, sense)
        if flag < 0:
            return None
        multipliers = np.asarray(info["lam"], dtype=float)
        active = self._cold.copy()
        active[self._rows_free & (multipliers > 0)] = _ACTIVE
        active[self._rows_free & (multipliers < 0)] = _ACTIVE | _LOWER
        self._sense = active
        return np.asarray(d, dtype=float), multipliers[self.n:]


__all__ = ["WarmStartedQP"]

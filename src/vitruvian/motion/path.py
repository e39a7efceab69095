r"""Cartesian end-effector paths: minimum jerk (Flash & Hogan 1985; motion.md §3).

.. math:: x(\tau) = x_0 + (x_f - x_0)\,(10\tau^3 - 15\tau^4 + 6\tau^5),\qquad \tau = t/T

With via points the path is piecewise minimum-jerk: each leg is a straight minimum-jerk move
that starts and ends at rest at its via point (the DEFAULT; Flash & Hogan's smooth via-point
solution is not needed for the seed's example), legs timed in proportion to their length.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vitruvian.errors import ProblemError


def minimum_jerk_profile(tau: np.ndarray, derivative: int = 0) -> np.ndarray:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ or its first/second/third derivative w.r.t. τ (τ ∈ [0, 1])."""
    tau = np.asarray(tau, dtype=float)
    if derivative == 0:
        return tau**3 * (10 - 15 * tau + 6 * tau**2)
    if derivative == 1:
        return 30 * tau**2 - 60 * tau**3 + 30 * tau**4
    if derivative == 2:
        return 60 * tau - 180 * tau**2 + 120 * tau**3
    if derivative == 3:
        return 60 - 360 * tau + 360 * tau**2
    raise ProblemError(f"minimum-jerk derivative {derivative} is not available (0–3).")


@dataclass(frozen=True)
class MinimumJerkPath:
    """A (piecewise) minimum-jerk path through ``points`` [m] in normalised time [0, 1].

    Args:
        points: (k, 3) with k ≥ 2: start, via points, end [m], world frame.
        times: Normalised arrival time of each point (k,), increasing from 0 to 1; default
            proportional to the leg lengths.
    """

    points: np.ndarray
    times: np.ndarray | None = None

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
            raise ProblemError(f"path points have shape {pts.shape}; expected (k ≥ 2, 3) [m].")
        if self.times is None:
            lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            total = lengths.sum()
            times = np.concatenate([[0.0], np.cumsum(lengths) / total]) if total > 0 else \
                np.linspace(0, 1, len(pts))
        else:
            times = np.array(self.times, dtype=float)
            if times.shape != (len(pts),) or abs(times[0]) > 1e-12 or abs(times[-1] - 1) > 1e-12 \
                    or np.any(np.diff(times) <= 0):
                raise ProblemError(f"path times {times.tolist()} must increase from 0 to 1, one "
                                   f"per point.")
        pts.setflags(write=False)
        times.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "times", times)

    @classmethod
    def between(cls, start: Sequence[float], end: Sequence[float],
                via: Sequence[Sequence[float]] = ()) -> MinimumJerkPath:
        """From ``start`` through ``via`` to ``end`` [m]."""
        return cls(np.vstack([np.asarray(start, float)[None]] +
                             [np.asarray(v, float)[None] for v in via] +
                             [np.asarray(end, float)[None]]))

    def evaluate(self, t: np.ndarray, duration: float = 1.0, derivative: int = 0) -> np.ndarray:
        """Position [m] (or velocity [m/s], acceleration [m/s²]) at normalised times ``t``
        for a motion of ``duration`` [s]; shape (len(t), 3)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((len(t), 3))
        leg = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.points) - 2)
        t0, t1 = self.times[leg], self.times[leg + 1]
        span = t1 - t0
        tau = np.clip((t - t0) / span, 0.0, 1.0)
        s = minimum_jerk_profile(tau, derivative)
        delta = self.points[leg + 1] - self.points[leg]
        scale = (span * duration) ** derivative
        out = delta * (s / scale)[:, None]
        if derivative == 0:
            out = out + self.points[leg]
        return out


__all__ = ["MinimumJerkPath", "minimum_jerk_profile"]

"""Solved starts for cold solves: nearest neighbour over a feature of the parameters.

A local SQP converges from a start near the solution; from a far one (the neutral posture for
a target across the workspace) it may not. A :class:`StartLibrary` holds solutions of the same
NLP for sampled parameters, each under a short key (for posture prediction, the reach target
[m]); a cold solve starts from the solutions whose keys are nearest to its own.

Building one: sample feasible points (for reach, random postures within the joint limits give
reachable targets by forward kinematics), solve at each with the sample itself as the start
(the compiled SQP, a fallback solver where it fails), keep the converged ones. It is built
once per NLP and cached as a ``.npz`` next to the compiled code.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vitruvian.errors import ProblemError
from vitruvian.io.atomic import write_bytes_atomic

#: A solver: (x0, p, lam_g0, lam_x0) -> (x, lam_g, lam_x) or None if it failed.
Solve = Callable[[np.ndarray, np.ndarray], "tuple[np.ndarray, np.ndarray, np.ndarray] | None"]


@dataclass(frozen=True)
class StartLibrary:
    """Solutions ``x``, ``lam_g``, ``lam_x`` of one NLP under keys (one row each).

    Attributes:
        keys: (N, k) features of the parameters (e.g. reach targets [m]).
        x: (N, n) solutions.
        lam_g: (N, m) constraint multipliers (CasADi sign).
        lam_x: (N, n) bound multipliers.
    """

    keys: np.ndarray
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray

    def __post_init__(self) -> None:
        rows = {name: np.shape(getattr(self, name))[0] if np.ndim(getattr(self, name)) == 2
                else -1 for name in ("keys", "x", "lam_g", "lam_x")}
        if len(set(rows.values())) != 1 or -1 in rows.values():
            raise ProblemError(f"a start library needs 2-D arrays with one row per entry; got "
                               f"rows {rows}.")
        if rows["keys"] == 0:
            raise ProblemError("a start library needs at least one entry; none converged.")

    def __len__(self) -> int:
        return int(self.keys.shape[0])

    def nearest(self, key: np.ndarray, count: int = 1) -> np.ndarray:
        """Indices of the ``count`` entries nearest to ``key`` (Euclidean), nearest first."""
        distance = np.sum((self.keys - np.asarray(key, dtype=float)) ** 2, axis=1)
        count = min(int(count), len(self))
        if count == 1:
            return np.array([int(np.argmin(distance))])
        part = np.argpartition(distance, count - 1)[:count]
        return part[np.argsort(distance[part])]

    def to_bytes(self) -> bytes:
        buffer = io.BytesIO()
        np.savez(buffer, keys=self.keys, x=self.x, lam_g=self.lam_g, lam_x=self.lam_x)
        return buffer.getvalue()

    def save(self, path: str | Path) -> Path:
        """Write the library as ``.npz`` (atomically)."""
        return write_bytes_atomic(path, self.to_bytes())

    @classmethod
    def load(cls, path: str | Path) -> StartLibrary:
        with np.load(Path(path)) as data:
            return cls(keys=data["keys"], x=data["x"], lam_g=data["lam_g"],
                       lam_x=data["lam_x"])

    @classmethod
    def build(cls, samples: np.ndarray, keys: np.ndarray, parameters: np.ndarray,
              solve: Solve, fallback: Solve | None = None) -> tuple[StartLibrary, dict]:
        """Solve at every sample and keep the converged solutions.

        Args:
            samples: (N, n) starts, one per entry (feasible points, e.g. random postures).
            keys: (N, k) the key of each entry.
            parameters: (N, n_p) the NLP parameters of each entry.
            solve: The main solver (e.g. a :class:`CompiledSQP` wrapped to this signature).
            fallback: Tried where ``solve`` fails (e.g. IPOPT); None to drop those entries.

        Returns:
            The library and counts ``{"solved", "fallback", "dropped"}``.
        """
        kept: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        counts = {"solved": 0, "fallback": 0, "dropped": 0}
        for x0, key, p in zip(samples, keys, parameters, strict=True):
            result = solve(x0, p)
            if result is None and fallback is not None:
                result = fallback(x0, p)
                counts["fallback" if result is not None else "dropped"] += 1
            elif result is None:
                counts["dropped"] += 1
            else:
                counts["solved"] += 1
            if result is not None:
                kept.append((np.asarray(key, float), *result))
        if not kept:
            raise ProblemError("no sample of the start library converged; check the NLP.")
        keys_, x, lam_g, lam_x = (np.array([row[i] for row in kept]) for i in range(4))
        return cls(keys=keys_, x=x, lam_g=lam_g, lam_x=lam_x), counts


__all__ = ["StartLibrary"]

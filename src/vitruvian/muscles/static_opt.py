r"""Muscle forces by static optimisation (Abdel-Malek et al. 2006, Eq. 25), frame by frame,
warm-started.

.. math::

    \min_a \sum_i a_i^2 + \sum_j w\,u_j^2 \quad\text{s.t.}\quad
    \sum_i C_{ji}\,a_i + \rho_j u_j = \tau_j \;\; (\text{every DOF } j), \qquad 0 \le a_i \le 1

with C_ji = r_ji F_max,i [N·m at full activation]. Reserve actuators u (optimal torque ρ_j,
weight w) are optional. The QP is solved exactly through its dual: with multipliers λ, the
minimiser is a_i = clip(½ Σ_j λ_j C_ji, 0, 1), u_j = ρ_j λ_j / (2w), and λ solves the piecewise
linear equation C a(λ) + ρ u(λ) = τ, found by a semismooth Newton method with a line search on
the concave dual function (finite termination on the active set; each step one small linear
solve). Every frame starts from the previous frame's λ.

Without reserves an unreachable torque is still solved — with stiff internal reserves
(w = 1e6) — so that the report can name **every DOF and frame whose torque could not be met**
and by how much; :meth:`StaticOptimization.solve` then raises
:class:`~vitruvian.errors.NotConverged` carrying the full result, unless ``allow_failure``.
Nothing fails silently.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vitruvian.errors import NotConverged, ProblemError
from vitruvian.status import Status


@dataclass(frozen=True)
class Shortfall:
    """A DOF at a frame whose torque muscles could not provide [N·m]."""

    frame: int
    dof: str
    required: float
    by_muscles: float
    by_reserve: float


@dataclass(frozen=True)
class StaticOptimizationResult:
    """Activations over frames and a report of where muscles were not enough.

    Attributes:
        muscles, dofs: Names, in column / row order.
        activations: (n_frames, n_muscles), in [0, 1].
        reserve_torques: (n_frames, n_dofs) [N·m] (zero without reserves where feasible).
        torques: Required torques (n_frames, n_dofs) [N·m].
        muscle_torques: Torques the muscles produce (n_frames, n_dofs) [N·m].
        objective: Σ a² per frame (n_frames,).
        iterations: Newton iterations per frame.
        status: Overall :class:`Status`.
        shortfalls: Every (frame, DOF) that needed a reserve or could not be met.
        wall_time: [s]. message: Human-readable summary.
    """

    muscles: tuple[str, ...]
    dofs: tuple[str, ...]
    activations: np.ndarray
    reserve_torques: np.ndarray
    torques: np.ndarray
    muscle_torques: np.ndarray
    objective: np.ndarray
    iterations: np.ndarray
    status: Status
    shortfalls: tuple[Shortfall, ...]
    wall_time: float
    message: str
    forces: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def activation(self, muscle: str) -> np.ndarray:
        """Activation of one muscle over the frames."""
        return self.activations[:, self.muscles.index(muscle)]

    def report(self) -> str:
        """One line per (frame, DOF) shortfall, or a one-line all-clear."""
        if not self.shortfalls:
            return f"all {len(self.dofs)} DOF torques met by muscles in all " \
                   f"{self.activations.shape[0]} frames"
        kind = "needed reserve actuators" if self.status is Status.RESERVES else \
            "could not be met"
        lines = [f"{len(self.shortfalls)} (frame, DOF) torques {kind}:"]
        for s in self.shortfalls:
            lines.append(f"  frame {s.frame}: {s.dof}: required {s.required:.3f} N·m, muscles "
                         f"{s.by_muscles:.3f}, reserve {s.by_reserve:.3f}")
        return "\n".join(lines)


def _dual_solve(C: np.ndarray, tau: np.ndarray, D: np.ndarray, lam: np.ndarray, *,
                tol: float, max_iterations: int) -> tuple[np.ndarray, int, bool]:
    """Semismooth Newton on the dual of min a'a + u'Wu s.t. C a + P u = tau, 0 <= a <= 1.

    ``D`` = diag(P W^-1 P) / 2 (the reserves' contribution, > 0). Returns λ, iterations, ok.
    """

    def dual(lam_: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        s = 0.5 * (C.T @ lam_)
        a = np.clip(s, 0.0, 1.0)
        # ψ(2s) = max_a (2 s a − a²) summed; value of the dual function g(λ)
        psi = np.where(s <= 0, 0.0, np.where(s >= 1, 2 * s - 1, s * s))
        g = lam_ @ tau - psi.sum() - 0.5 * lam_ @ (D * lam_)
        return g, a, s

    g, a, s = dual(lam)
    for it in range(1, max_iterations + 1):
        F = C @ a + D * lam - tau
        if np.max(np.abs(F)) <= tol:
            return lam, it - 1, True
        free = (s > 0) & (s < 1)
        Cf = C[:, free]
        H = 0.5 * (Cf @ Cf.T) + np.diag(D)
        step = np.linalg.solve(H, -F)
        t = 1.0
        slope = -F @ step                     # directional derivative of g (ascent)
        for _ in range(40):
            trial = lam + t * step
            g_new, a_new, s_new = dual(trial)
            if g_new >= g + 1e-4 * t * slope:
                break
            t *= 0.5
        lam, g, a, s = trial, g_new, a_new, s_new
    F = C @ a + D * lam - tau
    return lam, max_iterations, bool(np.max(np.abs(F)) <= tol * 10)


@dataclass(frozen=True)
class StaticOptimization:
    """Abdel-Malek et al. 2006, Eq. 25 over frames.

    Args:
        muscles: Names of the action lines (columns of the coefficients).
        dofs: Names of the DOFs (torque equations).
        reserves: Optimal torque ρ [N·m] of a reserve actuator per DOF (a number for all, a
            mapping for some), or None for no reserves (shortfalls are then infeasibilities).
        reserve_weight: w in the objective (per unit reserve activation).
        tolerance: Torque residual accepted [N·m].

    >>> so = StaticOptimization(["flexor", "extensor"], ["elbow"])
    >>> result = so.solve(np.array([[[10.0, -5.0]]]), np.array([[2.0]]))
    >>> [round(float(a), 3) for a in result.activations[0]]
    [0.2, 0.0]
    """

    muscles: Sequence[str]
    dofs: Sequence[str]
    reserves: float | Mapping[str, float] | None = None
    reserve_weight: float = 1.0
    tolerance: float = 1e-8
    max_iterations: int = 100

    def __post_init__(self) -> None:
        object.__setattr__(self, "muscles", tuple(self.muscles))
        object.__setattr__(self, "dofs", tuple(self.dofs))
        if not self.muscles or not self.dofs:
            raise ProblemError("static optimisation needs at least one muscle and one DOF.")
        if not self.reserve_weight > 0:
            raise ProblemError(f"reserve_weight {self.reserve_weight!r} must be > 0.")
        if isinstance(self.reserves, Mapping):
            unknown = set(self.reserves) - set(self.dofs)
            if unknown:
                from vitruvian.errors import UnknownNameError

                raise UnknownNameError("DOF", min(unknown), self.dofs,
                                       where="reserves")

    def _reserve_vector(self) -> tuple[np.ndarray, bool]:
        if self.reserves is None:
            return np.full(len(self.dofs), 1.0), False
        if isinstance(self.reserves, Mapping):
            rho = np.array([float(self.reserves.get(d, 0.0)) for d in self.dofs])
        else:
            rho = np.full(len(self.dofs), float(self.reserves))
        if np.any(rho < 0):
            raise ProblemError("reserve optimal torques must be >= 0 N·m.")
        return rho, True

    def solve(self, coefficients: Any, torques: Any, *,
              allow_failure: bool = False) -> StaticOptimizationResult:
        """Solve every frame.

        Args:
            coefficients: C = r·F_max [N·m per unit activation], shape (n_frames, n_dofs,
                n_muscles) or (n_dofs, n_muscles) for all frames.
            torques: Required torques [N·m], (n_frames, n_dofs) or (n_dofs,).
            allow_failure: Return an INFEASIBLE/FAILED result instead of raising.

        Raises:
            NotConverged: a torque could not be met (no reserves) or the solver failed; the
                exception's ``.result`` names every frame and DOF.
        """
        start = time.perf_counter()
        tau = np.asarray(torques, dtype=float)
        if tau.ndim == 1:
            tau = tau[None, :]
        C = np.asarray(coefficients, dtype=float)
        nd, nm = len(self.dofs), len(self.muscles)
        if C.ndim == 2:
            C = np.broadcast_to(C, (tau.shape[0],) + C.shape)
        if C.shape[1:] != (nd, nm) or tau.shape[1] != nd or C.shape[0] != tau.shape[0]:
            raise ProblemError(f"coefficients have shape {C.shape} and torques {tau.shape}; "
                               f"expected (n_frames, {nd}, {nm}) and (n_frames, {nd}) for "
                               f"{nd} DOFs and {nm} muscles.")
        if not (np.all(np.isfinite(C)) and np.all(np.isfinite(tau))):
            raise ProblemError("coefficients and torques must be finite numbers.")
        rho, with_reserves = self._reserve_vector()
        weight = self.reserve_weight if with_reserves else 1e6
        D = np.where(rho > 0, rho ** 2 / (2.0 * weight), 0.0) + 1e-12
        nf = tau.shape[0]
        A = np.zeros((nf, nm))
        U = np.zeros((nf, nd))
        its = np.zeros(nf, dtype=int)
        failed: list[int] = []
        lam = np.zeros(nd)
        for f in range(nf):
            scale = max(1.0, float(np.max(np.abs(tau[f]))))
            lam, it, ok = _dual_solve(C[f], tau[f], D, lam, tol=self.tolerance * scale,
                                      max_iterations=self.max_iterations)
            if not ok:                                 # cold restart once
                lam, it2, ok = _dual_solve(C[f], tau[f], D, np.zeros(nd),
                                           tol=self.tolerance * scale,
                                           max_iterations=4 * self.max_iterations)
                it += it2
            if not ok:
                failed.append(f)
            A[f] = np.clip(0.5 * (C[f].T @ lam), 0.0, 1.0)
            U[f] = D * lam                             # reserve torque ρ u
            its[f] = it
        muscle_torques = np.einsum("fdm,fm->fd", C, A)
        limit = max(1e-6, 1e3 * self.tolerance)
        short = []
        for f, j in zip(*np.nonzero(np.abs(tau - muscle_torques) > limit), strict=True):
            short.append(Shortfall(int(f), self.dofs[j], float(tau[f, j]),
                                   float(muscle_torques[f, j]), float(U[f, j])))
        if failed:
            status = Status.FAILED
        elif short:
            status = Status.RESERVES if with_reserves else Status.INFEASIBLE
        else:
            status = Status.CONVERGED
        if failed:
            message = f"the QP did not converge in frames {failed[:10]}"
        elif short:
            frames = sorted({s.frame for s in short})
            dofs = sorted({s.dof for s in short}, key=self.dofs.index)
            verb = "needed reserve actuators" if with_reserves else "could not be met by muscles"
            message = (f"torques {verb} at {len(short)} (frame, DOF) pairs: DOFs "
                       f"{', '.join(dofs)}; frames {_ranges(frames)}")
        else:
            message = f"all torques met by muscles ({nf} frames)"
        result = StaticOptimizationResult(
            muscles=tuple(self.muscles), dofs=tuple(self.dofs), activations=A,
            reserve_torques=np.where(np.abs(U) > limit, U, 0.0), torques=tau,
            muscle_torques=muscle_torques, objective=np.sum(A ** 2, axis=1), iterations=its,
            status=status, shortfalls=tuple(short), wall_time=time.perf_counter() - start,
            message=message)
        if status in (Status.INFEASIBLE, Status.FAILED) and not allow_failure:
            raise NotConverged(message, result=result)
        return result


def _ranges(frames: list[int]) -> str:
    """'0-3, 7, 9-10' from sorted frame indices."""
    out: list[str] = []
    start: int | None = None
    prev = 0                               # read only once start is set
    for f in frames:
        if start is None:
            start = prev = f
        elif f == prev + 1:
            prev = f
        else:
            out.append(f"{start}" if start == prev else f"{start}-{prev}")
            start = prev = f
    if start is not None:
        out.append(f"{start}" if start == prev else f"{start}-{prev}")
    return ", ".join(out)


def solve_static(coefficients: Mapping[str, Sequence[float]], torques: Mapping[str, float],
                 muscles: Sequence[str], *, reserves: float | None = None,
                 allow_failure: bool = False) -> StaticOptimizationResult:
    """One frame from named rows: ``coefficients[dof][i]`` is muscle i's torque at full
    activation about ``dof`` [N·m] (the form of the worked example of Abdel-Malek et al. 2006,
    §9.1.2)."""
    dofs = list(torques)
    for d in dofs:
        if d not in coefficients:
            raise ProblemError(f"no coefficients for DOF {d!r}; every torque needs a row of "
                               f"{len(muscles)} coefficients.")
        if len(coefficients[d]) != len(muscles):
            raise ProblemError(f"coefficients[{d!r}] has {len(coefficients[d])} values; "
                               f"expected one per muscle ({len(muscles)}).")
    extra = set(coefficients) - set(dofs)
    if extra:
        raise ProblemError(f"coefficients for {sorted(extra)} have no torque; add them to "
                           f"'torques'.")
    C = np.array([[float(c) for c in coefficients[d]] for d in dofs])
    tau = np.array([float(torques[d]) for d in dofs])
    return StaticOptimization(muscles, dofs, reserves=reserves).solve(
        C, tau, allow_failure=allow_failure)


__all__ = [
    "Shortfall",
    "StaticOptimization",
    "StaticOptimizationResult",
    "Status",
    "solve_static",
]

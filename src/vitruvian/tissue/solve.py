r"""Boundary conditions, the Newton solver, quasi-static load stepping and Newmark dynamics.

Dirichlet conditions act on the control points of a face. With open knot vectors those control
points define the face, so any affine motion of the face (a bone's rigid motion, a uniform
stretch) is imposed exactly. Newton's method runs on the free DOFs with the consistent tangent
and a backtracking line search; a load step that fails is halved, and after
``max_step_cuts`` halvings :class:`~vitruvian.errors.NotConverged` reports the step, load
factor and residual.

Newmark (tissue.md §5) with β = 1/4, γ = 1/2 (average acceleration): unconditionally stable
for linear problems, no numerical damping.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from vitruvian.errors import NotConverged, ProblemError
from vitruvian.tissue.assembly import Discretisation
from vitruvian.tissue.geometry import Muscle
from vitruvian.tissue.material import MuscleMaterial, check_activation
from vitruvian.tissue.nurbs import FACES, Face
from vitruvian.tissue.stress import StressField, stress_field

Array = NDArray[np.float64]
ProgressCallback = Callable[[float, str], None]


def _rotation_matrix(rotation_vector: Array) -> Array:
    """Rodrigues: rotation by |θ| [rad] about θ/|θ|."""
    angle = float(np.linalg.norm(rotation_vector))
    if angle == 0.0:
        return np.eye(3)
    k = rotation_vector / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


@dataclass(frozen=True)
class FaceMotion:
    """A Dirichlet condition: a face follows a rigid (or affine) motion, scaled by the load.

    At load factor ``s`` a control point ``P`` of the face moves by
    ``u = s t + (R(s θ) - I)(P - c) + s H (P - c)``: translation ``t``, rotation vector ``θ``
    about ``c`` and displacement gradient ``H``. All zero (the default) clamps the face.

    Attributes:
        face: ``u0, u1, v0, v1, w0`` (muscle origin) or ``w1`` (insertion).
        translation: Final translation t [m].
        rotation: Final rotation vector θ [rad] (bone rotation about ``centre``).
        gradient: Final displacement gradient H (3×3, row-major) [-], e.g. a uniform stretch.
        centre: Centre c of rotation/gradient [m]; None = centroid of the face's control points.
        components: Which displacement components (0 = x, 1 = y, 2 = z) are prescribed; the
            others stay free (a roller).
    """

    face: Face
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gradient: tuple[tuple[float, float, float], ...] | None = None
    centre: tuple[float, float, float] | None = None
    components: tuple[int, ...] = (0, 1, 2)

    def __post_init__(self) -> None:
        if self.face not in FACES:
            raise ProblemError(f"FaceMotion.face: {self.face!r} is not a face; use one of {', '.join(FACES)}.")
        for name in ("translation", "rotation"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ProblemError(f"FaceMotion.{name} must be 3 finite numbers; got {getattr(self, name)!r}.")
        if self.gradient is not None and np.asarray(self.gradient, dtype=float).shape != (3, 3):
            raise ProblemError(f"FaceMotion.gradient must be a 3×3 matrix; got {self.gradient!r}.")
        if not self.components or any(c not in (0, 1, 2) for c in self.components):
            raise ProblemError(
                f"FaceMotion.components must be a non-empty subset of (0, 1, 2); got {self.components!r}."
            )

    def displacement(self, points: Array, load: float) -> Array:
        """Displacement [m] of the given control points (n, 3) at load factor ``load``."""
        c = np.mean(points, axis=0) if self.centre is None else np.asarray(self.centre, float)
        relative = points - c
        R = _rotation_matrix(load * np.asarray(self.rotation, dtype=float))
        u = load * np.asarray(self.translation, float) + relative @ (R - np.eye(3)).T
        if self.gradient is not None:
            u = u + load * relative @ np.asarray(self.gradient, dtype=float).T
        return u


@dataclass(frozen=True)
class NewtonOptions:
    """Newton solver settings.

    Attributes:
        tolerance: Converged when |r_free| <= tolerance × force scale (the larger of the
            internal force norm including reactions and the inertia force norm), or below a
            round-off floor of 1e-14 × (largest modulus) × V^(2/3).
        max_iterations: Per load step or time step.
        max_step_cuts: Load-step halvings allowed before giving up (static only).
        line_search: Backtrack on the residual norm.
    """

    tolerance: float = 1e-8
    max_iterations: int = 25
    max_step_cuts: int = 6
    line_search: bool = True

    def __post_init__(self) -> None:
        if not (0 < self.tolerance < 1):
            raise ProblemError(f"NewtonOptions.tolerance must be in (0, 1); got {self.tolerance!r}.")
        if self.max_iterations < 1 or self.max_step_cuts < 0:
            raise ProblemError(
                "NewtonOptions: max_iterations must be >= 1 and max_step_cuts >= 0; got "
                f"{self.max_iterations!r}, {self.max_step_cuts!r}."
            )


@dataclass(frozen=True)
class StressResult:
    """A converged deformation and its stresses.

    Attributes:
        displacement: Control-point displacements, shape (n_control_points, 3) [m].
        field: Stresses at the Gauss points (see :class:`StressField`).
        load_factor: Fraction of the prescribed motion and activation reached (1 = all).
        activation: Activation used at that load [-].
        n_dofs: Total displacement DOFs (3 per control point).
        n_free_dofs: DOFs solved for (not prescribed).
        newton_iterations: Total Newton iterations over all steps.
        steps: Accepted load or time steps.
        wall_time: [s].
        residual: Final free residual norm [N].
    """

    displacement: Array
    field: StressField
    load_factor: float
    activation: float
    n_dofs: int
    n_free_dofs: int
    newton_iterations: int
    steps: int
    wall_time: float
    residual: float

    @property
    def max_von_mises(self) -> float:
        """Largest von Mises stress at the Gauss points [Pa]."""
        return float(self.field.von_mises.max())


@dataclass(frozen=True)
class DynamicResult:
    """A Newmark time history.

    Attributes:
        times: Output times, shape (n_steps + 1,) [s].
        displacements: Control-point displacements at each time, (n_steps + 1, n_cp, 3) [m].
        kinetic_energy: ½ vᵀ M v, shape (n_steps + 1,) [J].
        strain_energy: ∫ W dV, shape (n_steps + 1,) [J].
        final: The last state with its stresses.
    """

    times: Array
    displacements: Array
    kinetic_energy: Array
    strain_energy: Array
    final: StressResult

    @property
    def total_energy(self) -> Array:
        """Kinetic plus strain energy [J]."""
        return self.kinetic_energy + self.strain_energy


class _StepFailed(Exception):
    def __init__(self, reason: str, iterations: int, residual: float) -> None:
        super().__init__(reason)
        self.reason, self.iterations, self.residual = reason, iterations, residual


@dataclass
class StressProblem:
    """A muscle, its material, activation and boundary motions: the stress analysis description.

    Build it once; :meth:`solve_static` and :meth:`solve_dynamic` reuse its quadrature data.

    Args:
        muscle: The refined muscle solid (see :func:`~vitruvian.tissue.fusiform_muscle`).
        material: Material constants.
        supports: Face motions (Dirichlet conditions); at least enough to stop rigid motion.
        activation: Target activation α in [0, 1] (reached at load factor 1).
        n_gauss: Gauss points per direction per element (default degree + 1).
    """

    muscle: Muscle
    material: MuscleMaterial = field(default_factory=MuscleMaterial)
    supports: Sequence[FaceMotion] = ()
    activation: float = 0.0
    n_gauss: int | None = None

    def __post_init__(self) -> None:
        self.activation = check_activation(self.activation)
        if not self.supports:
            raise ProblemError(
                "StressProblem.supports is empty: give at least one FaceMotion (e.g. "
                "FaceMotion('w0') clamps the origin) or the solid floats freely."
            )
        self.discretisation = Discretisation(self.muscle, self.material, n_gauss=self.n_gauss)
        self._dirichlet()

    # ------------------------------------------------------------------ boundary conditions

    def _dirichlet(self) -> None:
        solid = self.muscle.solid
        points = solid.control_points.reshape(-1, 3)
        owner: dict[int, tuple[str, FaceMotion]] = {}
        for support in self.supports:
            for c in solid.face_indices(support.face):
                for comp in support.components:
                    owner[3 * int(c) + comp] = (support.face, support)
        self.fixed = np.array(sorted(owner), dtype=np.int64)
        self.free = np.setdiff1d(np.arange(self.discretisation.n_dofs), self.fixed)
        self._owners = owner
        # Consistency check where supports overlap (edges shared by two faces).
        values: dict[int, float] = {}
        for support in self.supports:
            idx = solid.face_indices(support.face)
            u = support.displacement(points[idx], 1.0)
            for c, uc in zip(idx, u, strict=True):
                for comp in support.components:
                    dof = 3 * int(c) + comp
                    if dof in values and abs(values[dof] - uc[comp]) > 1e-9 * (1 + abs(uc[comp])):
                        raise ProblemError(
                            f"supports disagree at control point {int(c)} (component {'xyz'[comp]}): "
                            f"{values[dof]:.6g} m vs {uc[comp]:.6g} m (face {support.face!r}). "
                            "Make the motions of touching faces agree on their shared edge."
                        )
                    values[dof] = float(uc[comp])

    def prescribed(self, load: float) -> Array:
        """Prescribed displacements of the fixed DOFs at load factor ``load`` [m]."""
        solid = self.muscle.solid
        points = solid.control_points.reshape(-1, 3)
        u = np.zeros(self.discretisation.n_dofs)
        for support in self.supports:
            idx = solid.face_indices(support.face)
            d = support.displacement(points[idx], load)
            for comp in support.components:
                u[3 * idx + comp] = d[:, comp]
        return u[self.fixed]

    # ------------------------------------------------------------------ Newton

    def _newton(
        self,
        u_start: Array,
        target_fixed: Array,
        activation: float,
        options: NewtonOptions,
        *,
        inertia: tuple[sp.csr_matrix, float, Array] | None = None,
    ) -> tuple[Array, int, float]:
        """Solve one step; ``inertia = (M, c, b)`` adds ``M (c u - b)`` to the residual."""
        disc = self.discretisation
        free, fixed = self.free, self.fixed
        u = u_start.copy()
        pending = target_fixed - u[fixed]
        # Absolute floor: round-off level of forces in the stiffest material present.
        floor = 1e-14 * disc.stiffness_scale * disc.volume ** (2.0 / 3.0)
        last_residual = math.inf

        def evaluate(u_trial: Array, tangent: bool) -> tuple[float, Array, sp.csr_matrix | None, float, float]:
            energy, f, K, min_det = disc.assemble(u_trial, activation, tangent=tangent)
            scale = float(np.linalg.norm(f)) if np.all(np.isfinite(f)) else math.inf
            if inertia is not None and np.all(np.isfinite(f)):
                M, c, b = inertia
                Mu, Mb = M @ u_trial, M @ b
                f = f + c * Mu - Mb
                energy += float(0.5 * c * u_trial @ Mu - b @ Mu)
                # round-off of c M u - M b scales with its terms, not with their difference
                scale = max(scale, float(np.linalg.norm(c * Mu)), float(np.linalg.norm(Mb)))
                if K is not None:
                    K = (K + c * M).tocsr()
            return energy, f, K, min_det, scale

        cached: tuple[float, Array, sp.csr_matrix | None, float, float] | None = None
        full_steps = True
        for iteration in range(1, options.max_iterations + 1):
            energy, f, K, min_det, scale = cached if cached is not None else evaluate(u, True)
            cached = None
            if not min_det > 0:
                raise _StepFailed(f"an element inverted (min det F = {min_det:.3g})", iteration, math.nan)
            r_free = f[free]
            norm = float(np.linalg.norm(r_free))
            last_residual = norm
            if not np.any(pending) and norm <= max(options.tolerance * scale, floor):
                return u, iteration - 1, norm
            assert K is not None
            rhs = -(r_free + K[free][:, fixed] @ pending)
            try:
                du_free = spla.spsolve(K[free][:, free].tocsc(), rhs)
            except RuntimeError as err:  # singular factor
                raise _StepFailed(f"singular tangent ({err})", iteration, norm) from err
            if not np.all(np.isfinite(du_free)):
                raise _StepFailed("singular tangent (no rigid-body restraint?)", iteration, norm)
            du = np.zeros_like(u)
            du[free] = du_free
            du[fixed] = pending
            # Backtracking line search: Armijo on the potential energy (the weak form is its
            # stationarity) while the Newton step clearly descends it; on the residual norm
            # otherwise, e.g. near convergence, where energy differences drown in round-off.
            # A step that still moves the supports is only shortened if it inverts an element.
            slope = float(r_free @ du_free)
            use_energy = slope < -1e-9 * (abs(energy) + floor)
            step = 1.0
            best: tuple[float, float] | None = None
            for _ in range(10 if options.line_search else 1):
                trial = u + step * du
                # If the last full step was taken, expect this one too: assemble its tangent
                # now for reuse in the next iteration.
                evaluation = evaluate(trial, step == 1.0 and full_steps)
                e_t, f_t, _, det_t, _ = evaluation
                ok = bool(det_t > 0 and np.all(np.isfinite(f_t)))
                merit = float(np.linalg.norm(f_t[free])) if ok else math.inf
                if ok and np.any(pending):
                    best = (step, merit)
                    break
                if use_energy:
                    accept = e_t <= energy + 1e-4 * step * slope
                else:
                    accept = merit <= (1 - 1e-4 * step) * norm
                if ok and accept:
                    best = (step, merit)
                    break
                if ok and (best is None or merit < best[1]):
                    best = (step, merit)
                step *= 0.5
            if best is None:
                raise _StepFailed("every line-search step inverted an element", iteration, norm)
            step = best[0]
            full_steps = step == 1.0
            if full_steps and evaluation[2] is not None:
                cached = evaluation
            u = u + step * du
            pending = pending * (1 - step)
            if np.max(np.abs(pending), initial=0.0) < 1e-15:
                pending = np.zeros_like(pending)
        raise _StepFailed(f"no convergence in {options.max_iterations} iterations", options.max_iterations,
                          last_residual)

    # ------------------------------------------------------------------ static

    def solve_static(
        self,
        *,
        steps: int = 10,
        options: NewtonOptions = NewtonOptions(),
        progress: ProgressCallback | None = None,
    ) -> StressResult:
        """Quasi-static load stepping: motions and activation ramp together from 0 to 1.

        Args:
            steps: Number of equal load steps; a failed step is halved, and the increment grows
                back (never beyond ``1/steps``) after easy steps.
            options: Newton settings.
            progress: Called as ``progress(load_factor, message)`` after each accepted step.

        Returns:
            The converged state at full load.

        Raises:
            NotConverged: if a step fails after ``options.max_step_cuts`` halvings; the message
                gives the step, load factor and residual, ``.result`` the last converged state.
        """
        if int(steps) != steps or steps < 1:
            raise ProblemError(f"steps must be an integer >= 1; got {steps!r}.")
        t0 = time.perf_counter()
        disc = self.discretisation
        u = np.zeros(disc.n_dofs)
        load, increment, cuts = 0.0, 1.0 / steps, 0
        total_iterations, accepted, residual = 0, 0, 0.0
        while load < 1.0 - 1e-12:
            target = min(1.0, load + increment)
            try:
                u_new, iterations, residual = self._newton(
                    u, self.prescribed(target), self.activation * target, options
                )
            except _StepFailed as failure:
                total_iterations += failure.iterations
                cuts += 1
                if cuts > options.max_step_cuts:
                    partial = self._result(u, load, total_iterations, accepted, t0, residual)
                    raise NotConverged(
                        f"Newton failed in load step {accepted + 1} (load factor {load:.4g} -> "
                        f"{target:.4g}): {failure.reason}; residual {failure.residual:.3e} N after "
                        f"{failure.iterations} iterations, {cuts - 1} step halvings. "
                        "Try more steps, a finer mesh or a smaller motion.",
                        result=partial,
                    ) from None
                increment /= 2
                continue
            u, load = u_new, target
            total_iterations += iterations
            accepted += 1
            if iterations <= options.max_iterations // 4:  # easy step: grow back towards 1/steps
                increment = min(2 * increment, 1.0 / steps)
            if progress is not None:
                progress(load, f"step {accepted}: {iterations} Newton iterations")
        return self._result(u, load, total_iterations, accepted, t0, residual)

    def _result(self, u: Array, load: float, iterations: int, steps: int, t0: float,
                residual: float) -> StressResult:
        disc = self.discretisation
        activation = self.activation * load
        return StressResult(
            displacement=u.reshape(-1, 3).copy(),
            field=stress_field(disc.points, disc.material, u, activation,
                               F=disc.deformation_gradient(u).reshape(-1, 3, 3)),
            load_factor=load,
            activation=activation,
            n_dofs=disc.n_dofs,
            n_free_dofs=int(self.free.size),
            newton_iterations=iterations,
            steps=steps,
            wall_time=time.perf_counter() - t0,
            residual=residual,
        )

    # ------------------------------------------------------------------ dynamics

    def solve_dynamic(
        self,
        *,
        time_step: float,
        duration: float,
        load: Callable[[float], float] | None = None,
        initial_velocity: Array | None = None,
        beta: float = 0.25,
        gamma: float = 0.5,
        options: NewtonOptions = NewtonOptions(),
        progress: ProgressCallback | None = None,
    ) -> DynamicResult:
        """Implicit Newmark integration of ``M ü + f_int(u) = 0`` with moving supports.

        Args:
            time_step: Δt [s].
            duration: End time [s].
            load: Load factor s(t) in [0, 1] scaling motions and activation; default a linear
                ramp over the first half of ``duration``, then hold.
            initial_velocity: Control-point velocities (n_control_points, 3) [m/s]; default 0.
            beta, gamma: Newmark parameters (1/4, 1/2: average acceleration).
            options: Newton settings (no step cutting in time).
            progress: ``progress(fraction_done, message)`` after each step.

        Returns:
            The time history and the final state.

        Raises:
            NotConverged: if a time step's Newton solve fails (message gives time and residual).
        """
        if not (time_step > 0 and duration > 0 and math.isfinite(duration)):
            raise ProblemError(
                f"time_step and duration must be positive [s]; got {time_step!r}, {duration!r}."
            )
        if not (0 < beta <= 0.5 and 0 < gamma <= 1):
            raise ProblemError(f"Newmark beta in (0, 0.5], gamma in (0, 1]; got {beta!r}, {gamma!r}.")
        ramp = 0.5 * duration
        load_of = load or (lambda t: min(1.0, t / ramp))
        t0 = time.perf_counter()
        disc = self.discretisation
        free, fixed = self.free, self.fixed
        M = disc.mass_matrix()
        n_steps = int(math.ceil(duration / time_step - 1e-9))
        dt = duration / n_steps
        s0 = float(load_of(0.0))
        u = np.zeros(disc.n_dofs)
        u[fixed] = self.prescribed(s0)
        v = np.zeros(disc.n_dofs)
        if initial_velocity is not None:
            v0 = np.asarray(initial_velocity, dtype=float)
            if v0.shape != (disc.n_control_points, 3):
                raise ProblemError(
                    f"initial_velocity must have shape ({disc.n_control_points}, 3) [m/s]; got {v0.shape}."
                )
            v = v0.ravel().copy()
        energy, f, _, _ = disc.assemble(u, self.activation * s0, tangent=False)
        a = np.zeros(disc.n_dofs)
        Mff = M[free][:, free].tocsc()
        a[free] = spla.spsolve(Mff, -f[free])
        times = [0.0]
        history = [u.reshape(-1, 3).copy()]
        kinetic = [0.5 * float(v @ (M @ v))]
        strain = [energy]
        total_iterations, residual = 0, 0.0
        c = 1.0 / (beta * dt**2)
        for n in range(1, n_steps + 1):
            t = n * dt
            s = float(load_of(t))
            if not 0.0 <= s <= 1.0:
                raise ProblemError(f"load factor s(t) must stay in [0, 1]; s({t:g}) = {s!r}.")
            b = c * (u + dt * v) + (1.0 / (2 * beta) - 1.0) * a  # a_{n+1} = c u_{n+1} - b
            try:
                u_new, iterations, residual = self._newton(
                    u, self.prescribed(s), self.activation * s, options, inertia=(M, c, b)
                )
            except _StepFailed as failure:
                raise NotConverged(
                    f"Newmark step {n} (t = {t:.4g} s) failed: {failure.reason}; residual "
                    f"{failure.residual:.3e} N after {failure.iterations} iterations. Try a "
                    "smaller time_step.",
                    result=self._result(u, s, total_iterations, n - 1, t0, residual),
                ) from None
            a_new = c * u_new - b
            v = v + dt * ((1 - gamma) * a + gamma * a_new)
            u, a = u_new, a_new
            total_iterations += iterations
            energy, _, _, _ = disc.assemble(u, self.activation * s, tangent=False)
            times.append(t)
            history.append(u.reshape(-1, 3).copy())
            kinetic.append(0.5 * float(v @ (M @ v)))
            strain.append(energy)
            if progress is not None:
                progress(n / n_steps, f"t = {t:.4g} s")
        final = self._result(u, float(load_of(times[-1])), total_iterations, n_steps, t0, residual)
        return DynamicResult(
            times=np.array(times),
            displacements=np.array(history),
            kinetic_energy=np.array(kinetic),
            strain_energy=np.array(strain),
            final=final,
        )

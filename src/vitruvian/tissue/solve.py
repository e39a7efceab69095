r"""The Newton solver, quasi-static load stepping and Newmark dynamics of a stress problem.

Dirichlet conditions (:class:`~vitruvian.tissue.boundary.FaceMotion`) act on the control
points of a face. Newton's method runs on the free DOFs with the consistent tangent
and a backtracking line search; a load step that fails is halved, and after
``max_step_cuts`` halvings :class:`~vitruvian.errors.NotConverged` reports the step, load
factor and residual.

Newmark (1959) with β = 1/4, γ = 1/2 (average acceleration): unconditionally stable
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
from vitruvian.status import Status
from vitruvian.tissue.assembly import Discretisation, Volumetric
from vitruvian.tissue.boundary import FaceMotion
from vitruvian.tissue.geometry import Muscle
from vitruvian.tissue.material import MuscleMaterial, check_activation
from vitruvian.tissue.results import DynamicResult, StressResult
from vitruvian.tissue.stress import stress_field

Array = NDArray[np.float64]
ProgressCallback = Callable[[float, str], None]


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
            raise ProblemError("NewtonOptions.tolerance must be in (0, 1); "
                               f"got {self.tolerance!r}.")
        if self.max_iterations < 1 or self.max_step_cuts < 0:
            raise ProblemError(
                "NewtonOptions: max_iterations must be >= 1 and max_step_cuts >= 0; got "
                f"{self.max_iterations!r}, {self.max_step_cuts!r}."
            )


class _StepFailed(Exception):
    def __init__(self, reason: str, iterations: int, residual: float) -> None:
        super().__init__(reason)
        self.reason, self.iterations, self.residual = reason, iterations, residual


@dataclass(frozen=True)
class StressProblem:
    """A muscle, its material, activation and boundary motions: the stress analysis description.

    Build it once; :meth:`solve_static` and :meth:`solve_dynamic` reuse its quadrature data.

    Args:
        muscle: The refined muscle solid (see :func:`~vitruvian.tissue.fusiform_muscle`).
        material: Material constants.
        supports: Face motions (Dirichlet conditions); at least enough to stop rigid motion.
        activation: Target activation α in [0, 1] (reached at load factor 1).
        n_gauss: Gauss points per direction per element (default degree + 1).
        volumetric: ``"pointwise"`` (default, standard Galerkin), ``"linear_pressure"`` or
            ``"mean_dilatation"`` (projected volume ratio); see :class:`Discretisation`.

    After construction ``discretisation`` holds the quadrature data, and ``fixed`` / ``free``
    the prescribed and unknown DOF indices.
    """

    muscle: Muscle
    material: MuscleMaterial = field(default_factory=MuscleMaterial)
    supports: Sequence[FaceMotion] = ()
    activation: float = 0.0
    n_gauss: int | None = None
    volumetric: Volumetric = "pointwise"
    # Derived in __post_init__ (not arguments, not compared): quadrature data and DOF indices.
    discretisation: Discretisation = field(init=False, repr=False, compare=False)
    fixed: NDArray[np.int64] = field(init=False, repr=False, compare=False)
    free: NDArray[np.int64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "activation", check_activation(self.activation))
        object.__setattr__(self, "supports", tuple(self.supports))
        if not self.supports:
            raise ProblemError(
                "StressProblem.supports is empty: give at least one FaceMotion (e.g. "
                "FaceMotion('w0') clamps the origin) or the solid floats freely."
            )
        object.__setattr__(self, "discretisation", Discretisation(
            self.muscle, self.material, n_gauss=self.n_gauss, volumetric=self.volumetric))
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
        fixed = np.array(sorted(owner), dtype=np.int64)
        object.__setattr__(self, "fixed", fixed)
        object.__setattr__(self, "free", np.setdiff1d(np.arange(self.discretisation.n_dofs), fixed))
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
                            f"supports disagree at control point {int(c)} (component "
                            f"{'xyz'[comp]}): "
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
    ) -> tuple[Array, int, float, float]:
        """Solve one step; ``inertia = (M, c, b)`` adds ``M (c u - b)`` to the residual.

        Returns ``(u, iterations, residual norm [N], strain energy at u [J])``.
        """
        disc = self.discretisation
        free, fixed = self.free, self.fixed
        u = u_start.copy()
        pending = target_fixed - u[fixed]
        # Absolute floor: round-off level of forces in the stiffest material present.
        floor = 1e-14 * disc.stiffness_scale * disc.volume ** (2.0 / 3.0)
        last_residual = math.inf

        strain_energy = {"value": math.nan}

        def evaluate(u_trial: Array, tangent: bool) -> tuple[float, Array, sp.csr_matrix | None,
                                                             float, float]:
            energy, f, K, min_det = disc.assemble(u_trial, activation, tangent=tangent)
            strain_energy["value"] = energy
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
        cached_strain = math.nan
        full_steps = True
        for iteration in range(1, options.max_iterations + 1):
            if cached is not None:
                energy, f, K, min_det, scale = cached
                strain_energy["value"] = cached_strain
            else:
                energy, f, K, min_det, scale = evaluate(u, True)
            cached = None
            if not min_det > 0:
                raise _StepFailed(f"an element inverted (min det F = {min_det:.3g})", iteration,
                                  math.nan)
            r_free = f[free]
            norm = float(np.linalg.norm(r_free))
            last_residual = norm
            if not np.any(pending) and norm <= max(options.tolerance * scale, floor):
                return u, iteration - 1, norm, strain_energy["value"]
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
                cached, cached_strain = evaluation, strain_energy["value"]
            u = u + step * du
            pending = pending * (1 - step)
            if np.max(np.abs(pending), initial=0.0) < 1e-15:
                pending = np.zeros_like(pending)
        raise _StepFailed(f"no convergence in {options.max_iterations} iterations",
                          options.max_iterations,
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
                u_new, iterations, residual, _ = self._newton(
                    u, self.prescribed(target), self.activation * target, options
                )
            except _StepFailed as failure:
                total_iterations += failure.iterations
                cuts += 1
                if cuts > options.max_step_cuts:
                    partial = self._result(u, load, total_iterations, accepted, t0, residual,
                                           status=Status.FAILED)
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
                residual: float, *, status: Status = Status.CONVERGED) -> StressResult:
        disc = self.discretisation
        activation = self.activation * load
        return StressResult(
            displacement=u.reshape(-1, 3).copy(),
            field=stress_field(disc.points, disc.material, u, activation,
                               F=disc.deformation_gradient(u).reshape(-1, 3, 3),
                               pressure=self.pressures(u, disc.points.parametric, disc.points.X)),
            load_factor=load,
            activation=activation,
            n_dofs=disc.n_dofs,
            n_free_dofs=int(self.free.size),
            newton_iterations=iterations,
            steps=steps,
            wall_time=time.perf_counter() - t0,
            residual=residual,
            status=status,
        )

    def pressures(self, displacement: Array, parametric: Array, reference: Array) -> Array | None:
        """Projected pressure κ (ΠJ − 1) [Pa] at points given by their parametric (n, 3) and
        reference (n, 3) coordinates; None when the volumetric energy is pointwise."""
        return self.discretisation.pressure_at(np.ravel(displacement), parametric, reference)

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
            raise ProblemError(f"Newmark beta in (0, 0.5], gamma in (0, 1]; got {beta!r}, "
                               f"{gamma!r}.")
        ramp = 0.5 * duration
        load_of = load or (lambda t: min(1.0, t / ramp))
        t0 = time.perf_counter()
        disc = self.discretisation
        free, fixed = self.free, self.fixed
        M = disc.mass_matrix()
        n_steps = math.ceil(duration / time_step - 1e-9)
        dt = duration / n_steps
        s0 = float(load_of(0.0))
        u = np.zeros(disc.n_dofs)
        u[fixed] = self.prescribed(s0)
        v = np.zeros(disc.n_dofs)
        if initial_velocity is not None:
            v0 = np.asarray(initial_velocity, dtype=float)
            if v0.shape != (disc.n_control_points, 3):
                raise ProblemError(
                    f"initial_velocity must have shape ({disc.n_control_points}, 3) [m/s]; got "
                    f"{v0.shape}."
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
                u_new, iterations, residual, energy = self._newton(
                    u, self.prescribed(s), self.activation * s, options, inertia=(M, c, b)
                )
            except _StepFailed as failure:
                raise NotConverged(
                    f"Newmark step {n} (t = {t:.4g} s) failed: {failure.reason}; residual "
                    f"{failure.residual:.3e} N after {failure.iterations} iterations. Try a "
                    "smaller time_step.",
                    result=self._result(u, s, total_iterations, n - 1, t0, residual,
                                        status=Status.FAILED),
                ) from None
            a_new = c * u_new - b
            v = v + dt * ((1 - gamma) * a + gamma * a_new)
            u, a = u_new, a_new
            total_iterations += iterations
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


__all__ = ["DynamicResult", "FaceMotion", "NewtonOptions", "StressProblem", "StressResult"]

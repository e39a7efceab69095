"""Marker inverse kinematics on vitruvian's own model, and its motion file.

Each marker of the set is a point fixed on a model segment (its offset placed by
:func:`vitruvian.mocap.scaling.scale_to_static`, or given in the set). For each frame the free
coordinates minimise the weighted squared distances between the model's markers and the
measured ones within the joint limits (:class:`vitruvian.mocap.solver.MarkerIK`: exact
derivatives, compiled to C on request, warm-started from the previous frame); the others keep the
base posture (the model's neutral posture, with the marker set's ``fixed`` values). The first
frame starts from a rigid fit of the whole body to the markers (pelvis placed and turned by
the SVD solution of Arun et al. 1987), so a lab whose subject faces +y or sits at the table
needs no hand-made start.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import casadi
import numpy as np
from scipy.spatial.transform import Rotation

from vitruvian.errors import InputError, ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.mocap.landmarks import rigid_fit
from vitruvian.mocap.markerset import MarkerSet
from vitruvian.model import Model
from vitruvian.tasks import Context, Marker, MarkerTracking

_PELVIS = ("pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_rotation", "pelvis_list",
           "pelvis_tilt")


@dataclass(frozen=True)
class MarkerIKResult:
    """Marker IK of a trial on vitruvian's model.

    Attributes:
        times: (n,) [s]. q: (n, n_dof) full posture [rad or m] (fixed DOFs at the base).
        names: Tracked marker names (m,). measured: (n, m, 3) [m] (NaN: not seen).
        virtual: (n, m, 3) the model's markers [m]. errors: (n, m) distances [m] (NaN where
        not seen). rms, max: (n,) per-frame RMS and largest error [m]. converged: (n,) bool.
        free: Indices of the solved DOFs. iterations: (n,). wall_time: (n,) [s].
    """

    times: np.ndarray
    q: np.ndarray
    names: tuple[str, ...]
    measured: np.ndarray
    virtual: np.ndarray
    errors: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    converged: np.ndarray
    free: np.ndarray
    iterations: np.ndarray
    wall_time: np.ndarray
    extra: Mapping[str, Any] = field(default_factory=dict)


def base_posture(model: Model, fixed: Mapping[str, float] | None = None) -> np.ndarray:
    """The posture the fixed DOFs keep: neutral, with ``fixed`` groups/DOFs set [rad or m]."""
    q = np.array(model.neutral, dtype=float)
    for name, value in (fixed or {}).items():
        q[model.group_indices([name])] = float(value)
    return np.clip(q, model.lower, model.upper)


def free_indices(model: Model, marker_set: MarkerSet | None = None,
                 free: Sequence[str] | None = None) -> np.ndarray:
    """Indices of the DOFs the IK solves.

    ``free`` (DOF groups or DOF names) wins; else the marker set's ``free`` list; else the
    groups of every DOF that moves a marker's segment (the pelvis included).

    Raises:
        UnknownNameError: an unknown group or DOF name.
        ProblemError: nothing free.
    """
    if free:
        indices = model.group_indices(list(free))
    elif marker_set is not None and marker_set.free:
        indices = model.group_indices(list(marker_set.free))
    elif marker_set is not None:
        groups: set[str] = set()
        for spec in marker_set.markers:
            dof = model.segments[model.segment_index(spec.segment)].parent_dof
            groups.update(model.dofs[i].group for i in model.ancestors(dof))
        indices = model.group_indices(sorted(groups))
    else:
        raise ProblemError("free_indices needs a marker set or a list of free DOF groups.")
    if indices.size == 0:
        raise ProblemError("no DOF is free; name DOF groups with --free (e.g. pelvis,right_arm).")
    return indices


def model_points(model: Model, marker_set: MarkerSet, names: Sequence[str] | None = None
                 ) -> list[Marker]:
    """The set's markers as points on ``model`` (offsets resolved; see MarkerSpec.offset_on)."""
    chosen = marker_set.marker_names if names is None else names
    return [Marker(spec.name, spec.segment, spec.offset_on(model), spec.weight)
            for spec in (marker_set.marker(n) for n in chosen)]


def point_positions(model: Model, q: np.ndarray, points: Sequence[Marker]) -> np.ndarray:
    """World positions (..., m, 3) [m] of ``points`` for postures ``q`` (..., n_dof)."""
    kin = Kinematics(model, np.asarray(q, dtype=float))
    return np.stack([np.asarray(kin.position(p.segment, p.offset)) for p in points], axis=-2)


class VitruvianMarkerIK:
    """Marker IK of a fixed list of points on vitruvian's model, compiled once.

    The cost is the protocol task :class:`vitruvian.tasks.MarkerTracking` (``self.task``): its
    model markers, built in a :class:`vitruvian.tasks.Context` of the free DOFs, and its
    per-marker weights go to the dedicated least-squares solver
    :class:`vitruvian.mocap.solver.MarkerIK`. The same task in a
    :class:`vitruvian.posture.PostureProblem` gives the same optimum (tested), there combined
    with any other task or measure.

    Args:
        model: The (scaled) model.
        points: Tracked markers (:class:`vitruvian.tasks.Marker`: segment, offset [m],
            weight), or the :class:`vitruvian.tasks.MarkerTracking` task itself.
        free: Indices of the free DOFs.
        base: Posture of the fixed DOFs (n_dof,) [rad or m].
        compile: Compile the derivatives to C (False: CasADi's virtual machine). Compiling
            pays off only on long trials: the C code embeds the subject's dimensions and
            offsets, so each new subject compiles anew (minutes for a two-arm set).
        hessian: "exact" (default; fewest iterations with large residuals) or
            "gauss_newton" (JᵀWJ), see MarkerIK.
    """

    def __init__(self, model: Model, points: Sequence[Marker] | MarkerTracking,
                 free: np.ndarray,
                 base: np.ndarray, *, compile: bool = False,
                 hessian: Literal["exact", "gauss_newton"] = "exact") -> None:
        from vitruvian.mocap.solver import MarkerIK

        if not isinstance(points, MarkerTracking) and not points:
            raise ProblemError("marker IK needs at least one tracked marker.")
        #: The cost, as a protocol task.
        self.task = points if isinstance(points, MarkerTracking) else MarkerTracking(
            tuple(points))
        self.task.check(model)
        self.model = model
        self.points = self.task.markers
        self.free = np.asarray(free, dtype=int)
        self.base = np.array(base, dtype=float)
        q_free = casadi.SX.sym("q", len(self.free))
        q_full = casadi.SX(self.base)
        for k, i in enumerate(self.free):
            q_full[int(i)] = q_free[k]
        context = Context(model, q_full, free=self.free)
        markers = self.task.model_markers(context.kinematics)
        self.solver = MarkerIK(q_free, markers, model.lower[self.free], model.upper[self.free],
                               name=f"vitruvian_ik_{len(self.free)}_{len(self.points)}",
                               hessian=hessian, compile=compile)
        self.weights = np.array(self.task.marker_weights, dtype=float)

    def full(self, q_free: np.ndarray) -> np.ndarray:
        """Full postures (..., n_dof) from free coordinates (..., n_free)."""
        q_free = np.asarray(q_free, dtype=float)
        q = np.broadcast_to(self.base, q_free.shape[:-1] + self.base.shape).copy()
        q[..., self.free] = q_free
        return q

    def _depths(self) -> np.ndarray:
        """For each point, how many free DOFs other than the pelvis move it."""
        free = set(self.free.tolist())
        pelvis = {self.model.dof_index(n) for n in _PELVIS if n in self.model.dof_names}
        depths = []
        for p in self.points:
            dof = self.model.segments[self.model.segment_index(p.segment)].parent_dof
            depths.append(sum(1 for i in self.model.ancestors(dof) if i in free and
                              i not in pelvis))
        return np.array(depths)

    def initial_guess(self, measured: np.ndarray, initial: np.ndarray | None = None
                      ) -> np.ndarray:
        """Free coordinates (n_free,) to start from: the body moved rigidly onto ``measured``.

        The posture is ``initial`` (n_dof,) or the base posture; the pelvis translations and
        rotations (when free) take the least-squares rigid transform (Arun et al. 1987) of the
        model's markers nearest the root (fewest free DOFs between them and the pelvis, at
        least 3 seen) onto the measured ones (m, 3) [m].
        """
        q = self.base.copy() if initial is None else np.array(initial, dtype=float)
        names = self.model.dof_names
        if all(n in names for n in _PELVIS) and \
                all(self.model.dof_index(n) in set(self.free.tolist()) for n in _PELVIS):
            pelvis = [self.model.dof_index(n) for n in _PELVIS]
            q[pelvis] = 0.0
            visible = np.all(np.isfinite(measured), axis=1)
            depths = self._depths()
            seen = visible.copy()
            for level in np.unique(depths):
                if np.sum(visible & (depths <= level)) >= 3:
                    seen = visible & (depths <= level)
                    break
            if seen.sum() >= 3:
                model_xyz = point_positions(self.model, q, self.points)
                R, c = rigid_fit(model_xyz[seen], measured[seen])
                if np.all(np.isfinite(R)):
                    origin = np.asarray(Kinematics(self.model, q).segment_pose("pelvis"))[:3, 3]
                    rot, lst, tilt = Rotation.from_matrix(R).as_euler("ZXY")
                    q[pelvis] = [*(c + R @ origin - origin), rot, lst, tilt]
        q = np.clip(q, self.model.lower, self.model.upper)
        return q[self.free]

    def solve(self, measured: np.ndarray, *, times: np.ndarray | None = None,
              q0: np.ndarray | None = None, initial: np.ndarray | None = None,
              coordinate_weight: float = 0.0,
              tolerance: float = 1e-8, progress: Callable[[int, int], None] | None = None,
              ) -> MarkerIKResult:
        """Solve every frame of ``measured`` (n, m, 3) [m] (NaN rows: marker not seen).

        Args:
            measured: Marker positions in the order of ``points``.
            times: (n,) [s]; default 0, 0.01, ...
            q0: Start of the first frame (n_dof,) as it is; default :meth:`initial_guess`.
            initial: Posture (n_dof,) that :meth:`initial_guess` moves onto the first frame
                (e.g. the solved static posture); default the base posture.
            coordinate_weight: Weight [1/rad²] of a pull of every free DOF toward the base
                posture (resolves redundancy; 0 = none).
            tolerance: Step tolerance [rad or m].
            progress: ``progress(frame, n_frames)`` after each frame.

        Raises:
            InputError: wrong array shape, or no frame with any marker.
        """
        measured = np.asarray(measured, dtype=float)
        m = len(self.points)
        if measured.ndim != 3 or measured.shape[1:] != (m, 3):
            raise InputError(f"measured markers have shape {measured.shape}; expected "
                             f"(frames, {m}, 3) [m].")
        n = measured.shape[0]
        seen_frames = np.flatnonzero(np.any(np.all(np.isfinite(measured), axis=2), axis=1))
        if seen_frames.size == 0:
            raise InputError("no frame of the trial shows any of the marker set's markers.")
        start = self.initial_guess(measured[seen_frames[0]], initial) if q0 is None \
            else np.asarray(q0, dtype=float)[self.free]
        values = weights = None
        if coordinate_weight > 0:
            values = self.base[self.free]
            weights = np.full(len(self.free), float(coordinate_weight))
        sol = self.solver.solve_trial(measured, self.weights, start, coordinate_values=values,
                                      coordinate_weights=weights, tolerance=tolerance,
                                      progress=progress)
        q = self.full(sol.q)
        virtual = point_positions(self.model, q, self.points)
        t = np.arange(n) * 0.01 if times is None else np.asarray(times, dtype=float)
        return MarkerIKResult(times=t, q=q, names=tuple(p.name for p in self.points),
                              measured=measured, virtual=virtual, errors=sol.errors,
                              rms=sol.rms, max=sol.max, converged=sol.converged,
                              free=self.free, iterations=sol.iterations,
                              wall_time=sol.wall_time)


def marker_ik(model: Model, marker_set: MarkerSet, names: Sequence[str], positions: np.ndarray,
              *, times: np.ndarray | None = None, free: Sequence[str] | None = None,
              fixed: Mapping[str, float] | None = None, initial: np.ndarray | None = None,
              compile: bool = False, progress: Callable[[int, int], None] | None = None,
              coordinate_weight: float | None = None) -> MarkerIKResult:
    """Marker IK of a trial on vitruvian's model.

    Args:
        model: The scaled model (``vitruvian mocap scale``).
        marker_set: The marker set, with offsets (calibrated or given).
        names: The trial's marker names (m_trial,).
        positions: (n, m_trial, 3) [m], vitruvian's world axes (z up), NaN gaps.
        times: (n,) [s].
        free: DOF groups/names to solve (default: the set's ``free``, see :func:`free_indices`).
        fixed: ``{group or DOF: value}`` of the base posture (default: the set's).
        initial: Posture (n_dof,) to start the first frame from, placed rigidly on it (e.g.
            the static posture of the scaled subject); default the base posture.
        compile: Compile the derivatives to C (pays off on long trials only; see
            :class:`VitruvianMarkerIK`).
        progress: ``progress(frame, n_frames)``.
        coordinate_weight: Pull of every free DOF toward the base posture [1/rad², 1/m²]
            (settles redundant DOFs such as a spine with few markers); default the set's
            ``coordinate_weight`` (0: none).

    Raises:
        InputError: a marker of the set absent from the trial or without data in any frame
            (named), or a marker without an offset.
        UnknownNameError: a segment or group the model lacks.
    """
    marker_set.check_model(model)
    marker_set.check_trial(names)
    index = {name: k for k, name in enumerate(names)}
    positions = np.asarray(positions, dtype=float)
    for spec in marker_set.markers:
        if not np.isfinite(positions[:, index[spec.name]]).all(axis=-1).any():
            raise InputError(f"marker {spec.name!r} of marker set {marker_set.name!r} has no "
                             f"data in any frame of the trial; remove it from the set or "
                             f"check the trial's labels.")
    points = model_points(model, marker_set)
    measured = np.asarray(positions, dtype=float)[:, [index[p.name] for p in points]]
    base = base_posture(model, marker_set.fixed if fixed is None else fixed)
    solver = VitruvianMarkerIK(model, points, free_indices(model, marker_set, free), base,
                               compile=compile)
    weight = marker_set.coordinate_weight if coordinate_weight is None else coordinate_weight
    return solver.solve(measured, times=times, initial=initial, progress=progress,
                        coordinate_weight=float(weight))


def motion_dict(model: Model, result: MarkerIKResult, *, name: str = "",
                source: str = "") -> dict[str, Any]:
    """Vitruvian's motion-file object of an IK result (``vitruvian serve --motion`` plays it).

    Frames carry ``t``, ``joints`` [rad or m], ``landmarks`` [m], ``markers`` (measured [m] or
    null), ``virtual_markers`` [m] and ``marker_errors`` [m]; ``totals`` hold the RMS summary.
    """
    from vitruvian.io.model_file import model_to_dict

    kin = Kinematics(model, result.q)
    landmarks = {lm: np.asarray(kin.position(lm)) for lm in model.landmark_names}
    names = model.dof_names
    frames = []

    def xyz(v: np.ndarray) -> list[float] | None:
        return [float(c) for c in v] if np.all(np.isfinite(v)) else None

    for j, t in enumerate(result.times):
        frames.append({
            "t": float(t),
            "joints": {d: float(v) for d, v in zip(names, result.q[j], strict=True)},
            "landmarks": {k: [float(c) for c in v[j]] for k, v in landmarks.items()},
            "markers": {k: xyz(result.measured[j, i]) for i, k in enumerate(result.names)},
            "virtual_markers": {k: xyz(result.virtual[j, i]) for i, k in enumerate(result.names)},
            "marker_errors": {k: (float(result.errors[j, i]) if np.isfinite(result.errors[j, i])
                                  else None) for i, k in enumerate(result.names)},
            "measures": {"marker_rms": float(result.rms[j]), "marker_max": float(result.max[j])},
        })
    rms = result.rms[np.isfinite(result.rms)]
    totals = {
        "status": "converged" if bool(np.all(result.converged)) else "partly_converged",
        "frames_converged": int(np.sum(result.converged)),
        "marker_rms_mean": float(np.mean(rms)) if rms.size else None,
        "marker_rms_max": float(np.max(rms)) if rms.size else None,
        "marker_error_max": float(np.nanmax(result.max)) if np.isfinite(result.max).any()
        else None,
        "free_dofs": [names[i] for i in result.free],
        "wall_time": float(np.sum(result.wall_time)),
        "source": source,
    }
    duration = float(result.times[-1] - result.times[0]) if len(result.times) > 1 else 0.0
    return {"format": "vitruvian-motion", "version": 1, "name": name, "duration": duration,
            "time_steps": len(result.times), "dof_names": list(names),
            "marker_names": list(result.names), "frames": frames, "totals": totals,
            "model": model_to_dict(model)}


__all__ = ["MarkerIKResult", "VitruvianMarkerIK", "base_posture", "free_indices",
           "marker_ik", "model_points", "motion_dict", "point_positions"]

r"""Captured joint angles of a reach: marker IK of its end on the subject's scaled model.

The posture comparison of :mod:`vitruvian.validation.reaching` uses arm points (elbow, wrist,
angles between them). Here the whole joint-angle vector is compared as well:

1. **Scale.** The model is scaled to the subject's static trial
   (:func:`vitruvian.mocap.scaling.scale_to_static`: sex, stature and mass, with the shoulder
   width, upper arm, forearm and hand lengths the static trial measures, and every marker
   placed on its segment at the solved static posture). The UE-ADL upper-limb set measures all
   four arm lengths, so the arm of the scaled model is the person's.
2. **Place.** The end frame's markers are put into the protocol's frame exactly as the
   target is (:func:`to_model_frame`): turned into body axes (``facing``), taken relative to
   the shoulder reference at the start, and added to the scaled model's shoulder at the seated
   posture (:data:`~vitruvian.validation.reaching.SEATED_JOINTS`), the trunk fixed.
3. **Solve.** Marker IK (:class:`vitruvian.mocap.ik.VitruvianMarkerIK`: weighted least
   squares of marker distances, exact derivatives, joint limits) of the markers the arm moves,
   with the same free joint DOFs as the prediction (the side's ``arm`` group: clavicle 2,
   shoulder 3, elbow, forearm, wrist 2) and the rest at the seated posture; from several
   starts, the smallest residual kept. By default (``place_trunk``) the trunk's translation is
   solved too, from the trunk markers (markers on the segments the arm hangs from: the
   sternum marker of UE-ADL): the trunk keeps the seated orientation but moves to where its
   markers are (no joint angle changes). Placed by the shoulder reference alone, the sternum
   marker lies 37–55 mm from the model's on ADL001 and the arm markers are left 23–35 mm RMS
   from the model's; with the translation solved, 3–10 mm and 16–22 mm (docs/validation.md).

The residuals say how good the IK is: the arm markers' RMS after the solve, and the distance
of the trunk markers from the model's (how well the seated trunk matches the person's).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.errors import InputError
from vitruvian.kinematics import Kinematics
from vitruvian.mocap.ik import VitruvianMarkerIK, model_points
from vitruvian.mocap.markerset import MarkerSet, read_marker_set
from vitruvian.mocap.scaling import ScaledSubject, scale_to_static
from vitruvian.model import Model
from vitruvian.validation.reaching import CapturedReach, Side, Subject, lab_to_body, seated_state

#: The root translations :class:`ArmIK` solves with ``place_trunk`` [m].
ROOT_TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")
#: Extra IK starts, as fractions of each free DOF's range from its lower limit (the seated
#: posture is always the first start).
IK_START_FRACTIONS = (0.35, 0.65)


@dataclass(frozen=True)
class CapturedAngles:
    """The captured arm's joint angles at the end of a reach (marker IK on the scaled model).

    Attributes:
        trial, task, side: As the :class:`~vitruvian.validation.CapturedReach`.
        dofs: The free DOFs' names (the side's ``arm`` group).
        angles: Their IK values (k,) [rad].
        markers: The tracked markers (moved by the free DOFs).
        marker_errors: Distance of each tracked marker from the model's after the IK (m,) [m]
            (NaN: not seen in the end frame).
        trunk_markers: Markers on the segments the arm hangs from (not moved by the IK).
        trunk_errors: Their distances from the model's [m]: the placement check.
        converged: The IK converged.
    """

    trial: str
    task: str
    side: Side
    dofs: tuple[str, ...]
    angles: np.ndarray
    markers: tuple[str, ...]
    marker_errors: np.ndarray
    trunk_markers: tuple[str, ...]
    trunk_errors: np.ndarray
    converged: bool

    @property
    def marker_rms(self) -> float:
        """RMS of the tracked markers' residuals [m]."""
        seen = self.marker_errors[np.isfinite(self.marker_errors)]
        return float(np.sqrt(np.mean(seen ** 2))) if seen.size else float("nan")

    @property
    def marker_max(self) -> float:
        """Largest tracked-marker residual [m]."""
        seen = self.marker_errors[np.isfinite(self.marker_errors)]
        return float(seen.max()) if seen.size else float("nan")

    @property
    def trunk_error(self) -> float:
        """RMS distance of the trunk markers from the model's [m] (NaN: none)."""
        seen = self.trunk_errors[np.isfinite(self.trunk_errors)]
        return float(np.sqrt(np.mean(seen ** 2))) if seen.size else float("nan")

    def angle(self, dof: str) -> float:
        """The IK value of one free DOF [rad]."""
        return float(self.angles[self.dofs.index(dof)])

    def to_dict(self) -> dict[str, Any]:
        """Angles in degrees, residuals in mm (keys carry the unit)."""
        return {"trial": self.trial, "task": self.task,
                "angles_deg": {d: round(float(np.degrees(a)), 2)
                               for d, a in zip(self.dofs, self.angles, strict=True)},
                "marker_rms_mm": round(1000.0 * self.marker_rms, 1),
                "marker_max_mm": round(1000.0 * self.marker_max, 1),
                "marker_errors_mm": {m: (round(1000.0 * float(e), 1) if np.isfinite(e)
                                         else None)
                                     for m, e in zip(self.markers, self.marker_errors,
                                                     strict=True)},
                "trunk_errors_mm": {m: (round(1000.0 * float(e), 1) if np.isfinite(e)
                                        else None)
                                    for m, e in zip(self.trunk_markers, self.trunk_errors,
                                                    strict=True)},
                "converged": self.converged}


def scale_subject(subject: Subject, static: Any, *,
                  marker_set: str | MarkerSet = "ue_adl_upper_limb") -> ScaledSubject:
    """The model scaled to the static trial (module docstring, step 1).

    Args:
        subject: Sex, stature and mass.
        static: The static trial (``names``, ``positions`` (n, m, 3) [m]).
        marker_set: A shipped set name, a YAML path or a :class:`MarkerSet`.

    Raises:
        InputError: a marker or landmark the set needs is absent from the static trial.
    """
    the_set = marker_set if isinstance(marker_set, MarkerSet) else read_marker_set(marker_set)
    return scale_to_static(the_set, list(static.names), np.asarray(static.positions, float),
                           sex=subject.sex, stature=subject.stature,
                           body_mass=subject.body_mass)


def to_model_frame(points: np.ndarray, captured: CapturedReach, shoulder: np.ndarray
                   ) -> np.ndarray:
    """Lab points (..., 3) [m] in the protocol's model frame (module docstring, step 2):
    ``shoulder + R (p − origin)`` with R the lab → body turn and origin the captured shoulder
    reference at the start.

    Raises:
        InputError: the captured reach does not carry its lab reference.
    """
    if captured.origin is None:
        raise InputError(f"captured reach {captured.trial!r} has no lab reference point; "
                         f"capture it with vitruvian.validation.capture_reaches.")
    R = lab_to_body(captured.facing)
    return np.asarray(shoulder, float) + (np.asarray(points, float) - captured.origin) @ R.T


def _arm_markers(model: Model, marker_set: MarkerSet, free: np.ndarray, side: Side
                 ) -> tuple[list[str], list[str]]:
    """The set's markers moved by the free DOFs, and those on the segments the arm hangs
    from (the trunk: ancestors of the arm's first segment)."""
    free_set = set(free.tolist())
    moved, trunk = [], []
    root = model.segments[model.segment_index(f"{side}_clavicle")] \
        if f"{side}_clavicle" in model.segment_names else None
    ancestors: set[str] = set()
    while root is not None and root.parent_segment:
        ancestors.add(root.parent_segment)
        root = model.segments[model.segment_index(root.parent_segment)]
    for spec in marker_set.markers:
        dof = model.segments[model.segment_index(spec.segment)].parent_dof
        if free_set & set(model.ancestors(dof)):
            moved.append(spec.name)
        elif spec.segment in ancestors:
            trunk.append(spec.name)
    return moved, trunk


class ArmIK:
    """Marker IK of one arm on the scaled model, trunk and other limbs at the seated posture.

    Args:
        scaled: The scaled subject (model and calibrated marker set).
        side: The reaching arm.
        seated_joints: The seated posture (default the protocol's).
        place_trunk: Also solve the trunk's translation (the root's three translations, no
            joint angle; the trunk markers then take part in the IK), so that the trunk sits
            where its markers are instead of where the shoulder-reference placement puts it.
            False: only the arm's DOFs are free, exactly as in the prediction.
    """

    def __init__(self, scaled: ScaledSubject, *, side: Side = "right",
                 seated_joints: Mapping[str, float] | None = None,
                 place_trunk: bool = True) -> None:
        model = scaled.model
        self.model, self.side, self.place_trunk = model, side, place_trunk
        self.seated = np.asarray(seated_state(model, seated_joints).q, dtype=float)
        self.free = model.group_indices([f"{side}_arm"])
        self.dofs = tuple(model.dof_names[i] for i in self.free)
        moved, trunk = _arm_markers(model, scaled.marker_set, self.free, side)
        if not moved:
            raise InputError(f"marker set {scaled.marker_set.name!r} has no marker on the "
                             f"{side} arm; the joint angles cannot be captured.")
        self.markers, self.trunk_markers = tuple(moved), tuple(trunk)
        self.points = model_points(model, scaled.marker_set, moved)
        self.trunk_points = model_points(model, scaled.marker_set, trunk)
        self.shoulder = np.asarray(Kinematics(model, self.seated).position(f"{side}_shoulder"))
        solved = self.free
        tracked = list(self.points)
        if place_trunk:
            missing = [n for n in ROOT_TRANSLATIONS if n not in model.dof_names]
            if missing:
                raise InputError(f"the model has no root translation {missing[0]!r}; capture "
                                 f"the joint angles with place_trunk=False.")
            solved = np.concatenate([self.free, [model.dof_index(n) for n in ROOT_TRANSLATIONS]])
            tracked += list(self.trunk_points)
        self.tracked = tuple(p.name for p in tracked)
        self.ik = VitruvianMarkerIK(model, tracked, solved, self.seated)
        lower, upper = model.lower[self.free], model.upper[self.free]
        self.starts = [self.seated]
        for fraction in IK_START_FRACTIONS:
            start = self.seated.copy()
            start[self.free] = lower + fraction * (upper - lower)
            self.starts.append(start)

    def solve(self, measured: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, bool]:
        """Solve one posture from model-frame marker positions ``{name: (3,)}`` [m] (absent
        or NaN: not seen).

        Returns:
            The full posture (n_dof,), the arm markers' residuals (m,) [m] and whether the IK
            converged.
        """
        nan = np.full(3, np.nan)
        target = np.array([np.asarray(measured.get(n, nan), float) for n in self.tracked])
        best = None
        for start in self.starts:
            result = self.ik.solve(target[None], q0=start)
            cost = float(np.nansum(result.errors[0] ** 2))
            if best is None or cost < best[0] - 1e-12:
                best = (cost, result)
        assert best is not None
        result = best[1]
        return result.q[0], result.errors[0][:len(self.markers)], bool(result.converged[0])

    def trunk_errors(self, q: np.ndarray, measured: Mapping[str, np.ndarray]) -> np.ndarray:
        """Distances [m] of the trunk markers from the model's at posture ``q``."""
        if not self.trunk_points:
            return np.zeros(0)
        kin = Kinematics(self.model, np.asarray(q, float))
        nan = np.full(3, np.nan)
        return np.array([float(np.linalg.norm(np.asarray(kin.position(p.segment, p.offset))
                                              - np.asarray(measured.get(p.name, nan), float)))
                         for p in self.trunk_points])


def capture_joint_angles(scaled: ScaledSubject, trials: Mapping[str, Any],
                         captured: Sequence[CapturedReach], *,
                         seated_joints: Mapping[str, float] | None = None,
                         place_trunk: bool = True) -> list[CapturedAngles]:
    """Marker IK of the end of every captured reach (module docstring, steps 2–3).

    Args:
        scaled: From :func:`scale_subject`.
        trials: ``{name: trial}`` (``names``, ``positions``), holding every captured reach.
        captured: From :func:`~vitruvian.validation.capture_reaches` (their end frames and
            lab reference points).
        seated_joints: The seated posture (default the protocol's).
        place_trunk: Also solve the trunk's translation (:class:`ArmIK`).

    Raises:
        InputError: a captured reach without its trial, or a marker set without arm markers.
    """
    solvers: dict[str, ArmIK] = {}
    out = []
    for reach in captured:
        if reach.trial not in trials:
            raise InputError(f"no trial named {reach.trial!r} for the joint-angle IK; give "
                             f"the trials the reaches were captured from.")
        if reach.side not in solvers:
            solvers[reach.side] = ArmIK(scaled, side=reach.side, seated_joints=seated_joints,
                                        place_trunk=place_trunk)
        arm = solvers[reach.side]
        trial = trials[reach.trial]
        names = list(trial.names)
        frame = np.asarray(trial.positions, float)[reach.end_frame]
        wanted = [n for n in (*arm.markers, *arm.trunk_markers) if n in names]
        placed = to_model_frame(frame[[names.index(n) for n in wanted]], reach, arm.shoulder)
        measured = dict(zip(wanted, placed, strict=True))
        q, errors, converged = arm.solve(measured)
        out.append(CapturedAngles(
            trial=reach.trial, task=reach.task, side=reach.side, dofs=arm.dofs,
            angles=q[arm.free].copy(), markers=arm.markers, marker_errors=errors,
            trunk_markers=arm.trunk_markers, trunk_errors=arm.trunk_errors(q, measured),
            converged=converged))
    return out


__all__ = ["IK_START_FRACTIONS", "ROOT_TRANSLATIONS", "ArmIK", "CapturedAngles",
           "capture_joint_angles", "scale_subject", "to_model_frame"]

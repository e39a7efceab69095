"""Seating: put a manikin in a seat from the seat's geometry, as seating tools do.

A seat is described the way vehicle and furniture packages describe it (SAE J1100, *Motor
Vehicle Dimensions*; SAE J826, *Devices for Use in Defining and Measuring Vehicle Seating
Accommodation*; SAE J4004, *Positioning the H-Point Design Tool*):

* the **H-point** of the seat (the hip pivot of the J826 H-point manikin; for a driver's seat
  at its rearmost normal driving position this is the **SgRP**, seating reference point),
* the **cushion angle** (J1100 A27, the seat cushion line above horizontal) and the **back
  angle** (J1100 A40, the torso line rearward from vertical),
* the **depressed** cushion and backrest surfaces, as perpendicular distances from the H-point
  (``h_point_rise``, ``h_point_setback``), with their lengths and widths,
* the **floor** height and the **accelerator heel point** (AHP, J1100), or heels on the floor,
* the **seat track**: fore-aft and vertical travel of the whole seat from its design position.

Placement (closed form, then one posture solve, :func:`seat_manikin`):

1. The body's collision spheres (:mod:`vitruvian.posture.spheres`) are its surface: the
   manikin's H-point (landmark ``h_point``, the mid-hip point) goes where its pelvis sphere
   touches both the cushion and the backrest — the intersection of two lines offset from the
   two seat surfaces by the sphere radius. A small person's H-point therefore sits lower and
   further rearward than a tall person's, as in the seat.
2. With an AHP and seat-track travel, the track position is chosen so that the right hip is as
   far from the heel point as the leg is at the preferred knee angle (law of cosines on the
   thigh and the knee–heel distance), clipped to the travel.
3. A :class:`~vitruvian.posture.PostureProblem` with the root DOFs free: ``Reach`` puts the
   H-point there and the heels on the AHP / floor; ``Orientation`` lays the lower and upper
   trunk along the backrest, the head upright and the feet along the pedal or floor; the
   cushion and backrest (oriented boxes) and the floor (a plane) are obstacles for every
   body sphere, so nothing sinks in. Hand targets (a steering wheel, an armrest, a desk) are
   further ``Reach`` tasks.

A seat the manikin cannot sit in (legs too short for the heel point at the front of the
track, a seat too high for the heels to reach the floor) gives an ``INFEASIBLE`` result with
the closest posture, or :class:`~vitruvian.errors.NotConverged` unless ``allow_failure``.

The seat, the closed-form placement and the seated posture problem (everything a task file's
``seat:`` block needs, no solve) live in :mod:`vitruvian.posture.seat`, below this package, and
are importable from here as before; the oriented box is
:class:`vitruvian.tasks.obstacles.OrientedBoxObstacle`. This module solves and reports.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.errors import NotConverged
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model
from vitruvian.posture.result import PostureResult, SolverOptions
from vitruvian.posture.seat import (
    PREFERRED_KNEE_ANGLE,
    Seat,
    SeatPlacement,
    SeatSpec,
    place_in_seat,
    seat_spec,
    seat_task_problem,
    seated_problem,
)
from vitruvian.posture.seat import REST_ELBOW_FLEXION as REST_ELBOW_FLEXION
from vitruvian.posture.seat import REST_SHOULDER_FLEXION as REST_SHOULDER_FLEXION
from vitruvian.posture.seat import SHANK_INCLINATION as SHANK_INCLINATION
from vitruvian.posture.seat import THIGH_MARGIN as THIGH_MARGIN
from vitruvian.posture.seat import import_trimesh as import_trimesh
from vitruvian.posture.spheres import body_spheres
from vitruvian.tasks import Orientation, Reach
from vitruvian.tasks.obstacles import OrientedBoxObstacle

#: Tolerance [m] for "touching" a seat surface in :class:`SeatingResult` contact checks.
CONTACT_TOLERANCE = 0.010


# ---------------------------------------------------------------------- results
@dataclass(frozen=True)
class SeatingResult:
    """A seated posture and the checks a seating tool reports.

    Attributes:
        posture: The posture solve's result.
        placement: The closed-form placement (seat track position, H-point and heel targets).
        h_point: The manikin's H-point (3,) [m].
        h_point_height: Perpendicular distance of the H-point above the cushion surface [m].
        cushion_gap: Smallest clearance of the pelvis and thigh spheres to the cushion [m]
            (≈ 0: seated on it).
        back_gap: Smallest clearance of the pelvis and trunk spheres to the backrest [m].
        min_clearance: Smallest clearance of any body sphere to cushion, backrest, floor [m].
        knee_angles: Included knee angles ``{side: rad}``.
        eye_point: The ``eye_mid`` landmark (3,) [m].
    """

    posture: PostureResult
    placement: SeatPlacement
    h_point: np.ndarray
    h_point_height: float
    cushion_gap: float
    back_gap: float
    min_clearance: float
    knee_angles: Mapping[str, float]
    eye_point: np.ndarray

    @property
    def seated(self) -> bool:
        """Converged, nothing inside the seat or floor, pelvis on the cushion and back on the
        backrest (within :data:`CONTACT_TOLERANCE`)."""
        return bool(self.posture.status.ok and self.min_clearance > -1e-3
                    and self.cushion_gap < CONTACT_TOLERANCE
                    and self.back_gap < CONTACT_TOLERANCE)

    def to_dict(self) -> dict[str, Any]:
        seat = self.placement.seat
        dx, dz = seat.track_position or (0.0, 0.0)
        return {
            "status": self.posture.status.value,
            "seated": self.seated,
            "track_position_mm": [round(dx * 1000, 3), round(dz * 1000, 3)],
            "h_point": [float(v) for v in self.h_point],
            "h_point_height_mm": self.h_point_height * 1000,
            "cushion_gap_mm": self.cushion_gap * 1000,
            "back_gap_mm": self.back_gap * 1000,
            "min_clearance_mm": self.min_clearance * 1000,
            "knee_angles_deg": {k: math.degrees(v) for k, v in self.knee_angles.items()},
            "eye_point": [float(v) for v in self.eye_point],
            "note": self.placement.note,
        }


def seating_result(model: Model, posture: PostureResult,
                   placement: SeatPlacement) -> SeatingResult:
    """Measure a seated posture against its seat (clearances from the sphere geometry)."""
    seat = placement.seat
    q = np.asarray(posture.state.q)
    kin = Kinematics(model, q)
    spheres = body_spheres(model)
    centres = [np.asarray(kin.position(s.segment, s.offset)) for s in spheres]
    cushion, backrest, floor = seat.obstacles()

    def gap(obstacle: Any, regions: tuple[str, ...]) -> float:
        return min(obstacle.clearance_numeric(c, s.radius)
                   for c, s in zip(centres, spheres, strict=True) if s.region in regions)

    every = tuple({s.region for s in spheres})
    h = np.asarray(kin.position("h_point"))
    knees = {}
    for side in ("right", "left"):
        hip, knee, heel = (np.asarray(kin.position(f"{side}_{p}"))
                           for p in ("hip", "knee", "ankle"))
        a, b = hip - knee, heel - knee
        knees[side] = float(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b),
                                              -1, 1)))
    return SeatingResult(
        posture=posture, placement=placement, h_point=h,
        h_point_height=float(seat.cushion_normal @ (h - seat.bight)),
        cushion_gap=gap(cushion, ("pelvis", "right_thigh", "left_thigh")),
        back_gap=gap(backrest, ("pelvis", "trunk")),
        min_clearance=min(gap(o, every) for o in (cushion, backrest, floor)),
        knee_angles=knees, eye_point=np.asarray(kin.position("eye_mid")))


def seat_manikin(model: Model, seat: Seat, *, hands: Mapping[str, Any] | None = None,
                 tasks: Sequence[Reach | Orientation] = (),
                 targets: Mapping[str, Any] | None = None, obstacles: Sequence[Any] = (),
                 knee_angle: float = PREFERRED_KNEE_ANGLE,
                 options: SolverOptions | None = None,
                 allow_failure: bool = False) -> SeatingResult:
    """Sit ``model`` in ``seat``: closed-form placement, then one posture solve.

    Args:
        model: The manikin.
        seat: The seat.
        hands: ``{point: (x, y, z)}`` [m] hand points resting on surfaces.
        tasks, targets, obstacles: Further posture tasks, their targets and obstacles (the
            interior around the seat).
        knee_angle: Preferred knee included angle [rad] for choosing the track position.
        options: Solver options.
        allow_failure: Return an unseated result (status INFEASIBLE, the closest posture)
            instead of raising.

    Returns:
        A :class:`SeatingResult`.

    Raises:
        NotConverged: The manikin cannot sit in the seat (unless ``allow_failure``).

    >>> import vitruvian as vt
    >>> from vitruvian.environment.seating import Seat, seat_manikin
    >>> seat = Seat(h_point=(0.0, 0.0, 0.45), back_angle=0.17, cushion_angle=0.09)
    >>> result = seat_manikin(vt.Model.from_anthropometry(), seat)
    >>> result.seated
    True
    """
    problem, placement = seated_problem(model, seat, tasks=tasks, targets=targets,
                                        obstacles=obstacles, hands=hands,
                                        knee_angle=knee_angle)
    posture = problem.solve(options=options, allow_failure=True)
    result = seating_result(model, posture, placement)
    if not posture.status.ok and not allow_failure:
        note = f" ({placement.note})" if placement.note else ""
        raise NotConverged(f"the manikin (stature {model.anthropometry.stature:.3f} m) cannot "
                           f"sit in the seat: {posture.message}{note}", posture)
    return result


def seat_report(data: Any, model: Model, posture: PostureResult) -> dict[str, Any]:
    """The seating checks (:meth:`SeatingResult.to_dict`) of a task's seated posture."""
    spec = seat_spec(data)
    placement = place_in_seat(model, spec.build(), knee_angle=math.radians(spec.knee_angle_deg))
    return seating_result(model, posture, placement).to_dict()


__all__ = ["CONTACT_TOLERANCE", "PREFERRED_KNEE_ANGLE", "OrientedBoxObstacle", "Seat",
           "SeatPlacement", "SeatSpec", "SeatingResult", "place_in_seat", "seat_manikin",
           "seat_report", "seat_spec", "seat_task_problem", "seated_problem", "seating_result"]

"""A seat and the posture problem that sits a manikin in it (the closed-form part of seating).

A seat is described the way vehicle and furniture packages describe it (SAE J1100, *Motor
Vehicle Dimensions*; SAE J826, *Devices for Use in Defining and Measuring Vehicle Seating
Accommodation*; SAE J4004, *Positioning the H-Point Design Tool*): the H-point (SgRP for a
driver's seat), the cushion angle (J1100 A27) and back angle (J1100 A40), the depressed
cushion and backrest surfaces, the floor and the accelerator heel point (AHP), and the seat
track (:class:`Seat`).

:func:`place_in_seat` places the manikin in closed form: its H-point where the pelvis sphere
touches cushion and backrest, the track position for the heel point at the preferred knee
angle (law of cosines on thigh and knee–heel distance). :func:`seated_problem` turns the
placement into a :class:`~vitruvian.posture.PostureProblem` (H-point and heels reached, trunk
along the backrest, head upright, cushion, backrest and floor as obstacles), and
:func:`seat_task_problem` does so for a task file's ``seat:`` block (:class:`SeatSpec`).
Solving it and reporting on the seated posture is :mod:`vitruvian.environment.seating`
(``seat_manikin``, ``SeatingResult``); the names here are importable from there too.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from vitruvian.errors import MissingDependency, ProblemError
from vitruvian.geometry import as_vector3, rotation_y
from vitruvian.io.taskfile import validate
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model
from vitruvian.posture.objectives import Discomfort
from vitruvian.posture.problem import PostureProblem, initial_posture
from vitruvian.posture.spheres import BodySphere, body_spheres
from vitruvian.tasks import Orientation, PlaneObstacle, Reach, Task
from vitruvian.tasks.obstacles import OrientedBoxObstacle

#: DEFAULT preferred knee included angle [rad] used to choose the seat-track position when the
#: heels go on a heel point (a project choice: the middle of the range in which the solve
#: finds both the 5th-percentile female and the 95th-percentile male at their heel points).
PREFERRED_KNEE_ANGLE = math.radians(120.0)
#: DEFAULT resting arm posture [rad] of a seated manikin without hand targets (forearms
#: forward over the thighs, as in examples/tasks/seated.json).
REST_SHOULDER_FLEXION, REST_ELBOW_FLEXION = math.radians(30.0), math.radians(80.0)
#: DEFAULT forward inclination of the shanks [rad] for which an adjustable seat with heels
#: on the floor is raised or lowered (knees a little ahead of the heels).
SHANK_INCLINATION = math.radians(20.0)
#: DEFAULT angle [rad] of the thighs above the cushion line when the heels go on the floor.
THIGH_MARGIN = math.radians(1.0)


def import_trimesh() -> Any:
    """The ``trimesh`` module, or MissingDependency naming the extra."""
    try:
        import trimesh
    except ImportError as err:  # pragma: no cover - trimesh is in the skin extra
        raise MissingDependency("seat and vehicle meshes", "skin", err) from err
    return trimesh


def _vec3(value: Any) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in value)
    return (x, y, z)


# ---------------------------------------------------------------------- the seat
def _angle(value: float, what: str, lower_deg: float, upper_deg: float) -> float:
    if not (math.isfinite(value) and math.radians(lower_deg) <= value <= math.radians(upper_deg)):
        raise ProblemError(f"{what} {math.degrees(value):.4g}° is outside {lower_deg:g}–"
                           f"{upper_deg:g}°. Were radians and degrees mixed up?")
    return float(value)


def _length(value: float, what: str, lower: float, upper: float) -> float:
    if not (math.isfinite(value) and lower <= value <= upper):
        raise ProblemError(f"{what} {value!r} m is outside {lower:g}–{upper:g} m. Were "
                           f"millimetres given instead of metres?")
    return float(value)


def _travel(value: Any, what: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError) as err:
        raise ProblemError(f"{what} must be two numbers (rearmost/lowest, foremost/highest) "
                           f"[m]; got {value!r}.") from err
    if not (math.isfinite(lo) and math.isfinite(hi) and -1.0 <= lo <= hi <= 1.0):
        raise ProblemError(f"{what} {value!r} m must satisfy -1 ≤ first ≤ second ≤ 1 "
                           f"(travel from the design position, [m]).")
    return lo, hi


@dataclass(frozen=True)
class Seat:
    """A seat, parametric (SAE J1100 / J826 terms; see the module docstring). World frame:
    x forward, y to the occupant's left, z up [m]; angles [rad].

    Args:
        h_point: The seat's design H-point (SgRP for a driver's seat) at track position zero.
        cushion_angle: J1100 A27, cushion line above horizontal (front higher).
        back_angle: J1100 A40, torso (backrest) line rearward from vertical.
        h_point_rise: Perpendicular distance from the design H-point down to the depressed
            cushion surface. DEFAULT 0.11 m: the 50th-percentile male model's pelvis sphere
            radius, so that model's H-point lands on the design H-point.
        h_point_setback: Perpendicular distance from the design H-point back to the depressed
            backrest surface (DEFAULT 0.11 m, as ``h_point_rise``).
        cushion_length: Cushion depth from the seat bight (where cushion meets backrest);
            DEFAULT 0.40 m: longer cushions press a 5th-percentile female's calves.
        cushion_width, back_width: Widths across the seat.
        back_height: Backrest height from the bight along the back line.
        thickness: Slab thickness of cushion and backrest below/behind their surfaces.
        floor_height: Floor (heel surface) height z.
        heel_point: Accelerator heel point (AHP) for the right heel; ``None`` puts both heels
            on the floor ahead of the hips at the preferred knee angle.
        left_heel_point: Where the left heel rests; default level with the right heel (or on
            the floor) ahead of the left hip.
        pedal_angle: J1100 A47 pedal plane angle above horizontal, the foot's heel→toe line
            on the pedal; ``None`` keeps the feet flat on the floor.
        track_fore_aft: Seat travel (rearmost, foremost) from the design position along x.
        track_vertical: Seat travel (lowest, highest) from the design position along z.
        track_position: The seat's (fore-aft, vertical) track position; ``None`` chooses the
            fore-aft position for the heel point (see :func:`place_in_seat`).
    """

    h_point: tuple[float, float, float]
    cushion_angle: float = math.radians(14.0)
    back_angle: float = math.radians(22.0)
    h_point_rise: float = 0.11
    h_point_setback: float = 0.11
    cushion_length: float = 0.40
    cushion_width: float = 0.50
    back_height: float = 0.62
    back_width: float = 0.50
    thickness: float = 0.08
    floor_height: float = 0.0
    heel_point: tuple[float, float, float] | None = None
    left_heel_point: tuple[float, float, float] | None = None
    pedal_angle: float | None = None
    track_fore_aft: tuple[float, float] = (0.0, 0.0)
    track_vertical: tuple[float, float] = (0.0, 0.0)
    track_position: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "h_point", as_vector3(self.h_point, "seat h_point"))
        _angle(self.cushion_angle, "seat cushion_angle", -10.0, 40.0)
        _angle(self.back_angle, "seat back_angle", -10.0, 60.0)
        _length(self.h_point_rise, "seat h_point_rise", 0.02, 0.30)
        _length(self.h_point_setback, "seat h_point_setback", 0.02, 0.30)
        _length(self.cushion_length, "seat cushion_length", 0.15, 1.2)
        _length(self.cushion_width, "seat cushion_width", 0.2, 2.0)
        _length(self.back_height, "seat back_height", 0.1, 1.5)
        _length(self.back_width, "seat back_width", 0.2, 2.0)
        _length(self.thickness, "seat thickness", 0.005, 0.5)
        _length(self.floor_height, "seat floor_height", -5.0, 5.0)
        for name in ("heel_point", "left_heel_point"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, as_vector3(getattr(self, name), f"seat {name}"))
        if self.pedal_angle is not None:
            _angle(self.pedal_angle, "seat pedal_angle", -10.0, 85.0)
        object.__setattr__(self, "track_fore_aft", _travel(self.track_fore_aft,
                                                           "seat track_fore_aft"))
        object.__setattr__(self, "track_vertical", _travel(self.track_vertical,
                                                           "seat track_vertical"))
        if self.track_position is not None:
            try:
                dx, dz = (float(v) for v in self.track_position)
            except (TypeError, ValueError) as err:
                raise ProblemError(f"seat track_position must be two numbers (fore-aft, "
                                   f"vertical) [m]; got {self.track_position!r}.") from err
            for value, (lo, hi), what in ((dx, self.track_fore_aft, "fore-aft"),
                                          (dz, self.track_vertical, "vertical")):
                if not lo - 1e-12 <= value <= hi + 1e-12:
                    raise ProblemError(f"seat track_position {what} {value:g} m is outside the "
                                       f"track travel {lo:g}…{hi:g} m.")
            object.__setattr__(self, "track_position", (dx, dz))
        if self.h_point[2] - self.h_point_rise - self.thickness < self.floor_height - 1e-9 \
                and self.track_vertical[1] <= 0:
            raise ProblemError(f"seat cushion (H-point z {self.h_point[2]:g} m less rise "
                               f"{self.h_point_rise:g} m and thickness {self.thickness:g} m) "
                               f"reaches below the floor at z = {self.floor_height:g} m.")

    # ---------------------------------------------------------------- geometry
    def at(self, track_position: tuple[float, float]) -> Seat:
        """This seat moved to ``track_position`` (fore-aft, vertical) [m]."""
        return replace(self, track_position=(float(track_position[0]),
                                             float(track_position[1])))

    @property
    def offset(self) -> np.ndarray:
        """The track displacement (3,) [m] of the seat from its design position."""
        dx, dz = self.track_position or (0.0, 0.0)
        return np.array([dx, 0.0, dz])

    @property
    def design_h_point(self) -> np.ndarray:
        """The seat's H-point at its current track position (3,) [m]."""
        return np.array(self.h_point) + self.offset

    @property
    def cushion_normal(self) -> np.ndarray:
        """Unit normal of the cushion surface, pointing up out of the cushion."""
        a = self.cushion_angle
        return np.array([-math.sin(a), 0.0, math.cos(a)])

    @property
    def back_normal(self) -> np.ndarray:
        """Unit normal of the backrest surface, pointing forward out of the backrest."""
        b = self.back_angle
        return np.array([math.cos(b), 0.0, math.sin(b)])

    @property
    def cushion_direction(self) -> np.ndarray:
        a = self.cushion_angle
        return np.array([math.cos(a), 0.0, math.sin(a)])

    @property
    def back_direction(self) -> np.ndarray:
        """Unit vector up the backrest (the torso line)."""
        b = self.back_angle
        return np.array([-math.sin(b), 0.0, math.cos(b)])

    def offset_point(self, rise: float, setback: float) -> np.ndarray:
        """The point (3,) [m] at perpendicular distance ``rise`` above the cushion surface and
        ``setback`` in front of the backrest surface, on the seat's centre plane."""
        H = self.design_h_point
        n_c, n_b = self.cushion_normal, self.back_normal
        A = np.array([[n_c[0], n_c[2]], [n_b[0], n_b[2]]])
        rhs = np.array([rise - self.h_point_rise, setback - self.h_point_setback])
        if abs(np.linalg.det(A)) < 1e-6:
            raise ProblemError("seat cushion and backrest are parallel; check cushion_angle "
                               "and back_angle.")
        dx, dz = np.linalg.solve(A, rhs)
        return H + np.array([dx, 0.0, dz])

    @property
    def bight(self) -> np.ndarray:
        """Where the cushion surface meets the backrest surface (3,) [m]."""
        return self.offset_point(0.0, 0.0)

    def cushion(self) -> OrientedBoxObstacle:
        """The cushion as an oriented box below its depressed surface."""
        R = rotation_y(-self.cushion_angle)            # local x along the cushion line, z = normal
        centre = (self.bight + self.cushion_direction * self.cushion_length / 2
                  - self.cushion_normal * self.thickness / 2)
        return OrientedBoxObstacle(tuple(centre), tuple(map(tuple, R)),
                                   (self.cushion_length, self.cushion_width, self.thickness))

    def backrest(self) -> OrientedBoxObstacle:
        """The backrest as an oriented box behind its depressed surface."""
        R = rotation_y(-self.back_angle)                # local z up the back line, x = normal
        start = self.bight - self.back_normal * self.thickness / 2
        centre = start + self.back_direction * (self.back_height / 2)
        return OrientedBoxObstacle(tuple(centre), tuple(map(tuple, R)),
                                   (self.thickness, self.back_width, self.back_height))

    def floor(self) -> PlaneObstacle:
        return PlaneObstacle(point=(0.0, 0.0, self.floor_height), normal=(0.0, 0.0, 1.0))

    def obstacles(self) -> list[Any]:
        """Cushion, backrest and floor, as posture obstacles."""
        return [self.cushion(), self.backrest(), self.floor()]

    def to_trimesh(self) -> Any:
        """Cushion and backrest as one trimesh (for sight lines, pictures and checks)."""
        trimesh = import_trimesh()
        parts = [trimesh.Trimesh(*box.triangles(), process=True)
                 for box in (self.cushion(), self.backrest())]
        return trimesh.util.concatenate(parts)


# ---------------------------------------------------------------------- placement
@dataclass(frozen=True)
class SeatPlacement:
    """The closed-form part of seating: where the seat goes on its track and where the
    manikin's H-point and heels are asked to go [m]."""

    seat: Seat
    h_point: tuple[float, float, float]
    heels: Mapping[str, tuple[float, float, float]]
    knee_angle: float
    note: str


def _sphere_radius(spheres: Sequence[BodySphere], region: str) -> float:
    radii = [s.radius for s in spheres if s.region == region]
    return max(radii)


def _leg_geometry(model: Model, side: str) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Thigh (hip→knee) and shank (knee→ankle) lengths [m], the hip's offset from the H-point
    (3,) and the heel→ankle vector of a flat foot (3,), all at q = 0 (standing, feet flat)."""
    kin = Kinematics(model, np.zeros(model.n_dof))
    hip, knee, ankle, heel = (np.asarray(kin.position(f"{side}_{p}"))
                              for p in ("hip", "knee", "ankle", "heel"))
    return (float(np.linalg.norm(knee - hip)), float(np.linalg.norm(ankle - knee)),
            hip - np.asarray(kin.position("h_point")), ankle - heel)


def _ankle_from_heel(heel: np.ndarray, heel_to_ankle: np.ndarray, foot_angle: float
                     ) -> np.ndarray:
    """The ankle of a foot whose sole rises ``foot_angle`` [rad] from the heel."""
    return heel + rotation_y(-foot_angle) @ heel_to_ankle


def place_in_seat(model: Model, seat: Seat, *,
                  knee_angle: float = PREFERRED_KNEE_ANGLE) -> SeatPlacement:
    """Closed-form placement: the seat-track position, the manikin's H-point and heel points.

    Args:
        model: The manikin.
        seat: The seat; a ``None`` track position is chosen here (fore-aft, for the heel
            point, at the design height).
        knee_angle: Preferred knee included angle [rad] (π = straight).

    Returns:
        A :class:`SeatPlacement`.
    """
    _angle(knee_angle, "knee_angle", 60.0, 180.0)
    spheres = body_spheres(model)
    r_pelvis = _sphere_radius(spheres, "pelvis")
    note = ""
    foot_angle = seat.pedal_angle or 0.0
    thigh, shank, right_hip, right_foot = _leg_geometry(model, "right")
    _, _, left_hip, left_foot = _leg_geometry(model, "left")
    # hip → ankle distance at the preferred knee angle (law of cosines)
    reach = math.sqrt(thigh ** 2 + shank ** 2 - 2 * thigh * shank * math.cos(knee_angle))
    thigh_line = rotation_y(-THIGH_MARGIN) @ seat.cushion_direction
    if seat.track_position is None:
        dz = float(np.clip(0.0, *seat.track_vertical))
        if seat.heel_point is None and seat.track_vertical != (0.0, 0.0):
            # heels on the floor: raise or lower the seat so that the knee is as high above
            # the ankle as the shank is long times cos(SHANK_INCLINATION)
            knee = seat.offset_point(r_pelvis, r_pelvis) + right_hip + thigh * thigh_line
            wanted = shank * math.cos(SHANK_INCLINATION) + seat.floor_height + right_foot[2]
            dz = float(np.clip(wanted - knee[2], *seat.track_vertical))
        at0 = seat.at((0.0, dz))
        hip = at0.offset_point(r_pelvis, r_pelvis) + right_hip
        dx = 0.0
        if seat.heel_point is not None:
            ankle = _ankle_from_heel(np.asarray(seat.heel_point), right_foot, foot_angle)
            d = ankle - hip
            lateral2 = d[1] ** 2 + d[2] ** 2
            if reach ** 2 > lateral2:
                dx = d[0] - math.sqrt(reach ** 2 - lateral2)     # hip behind the ankle
            else:
                dx = d[0]
                note = "the heel point is closer than the preferred leg reach; "
        lo, hi = seat.track_fore_aft
        if dx < lo - 1e-9 or dx > hi + 1e-9:
            end = "rearmost" if dx < lo else "foremost"
            note += (f"the preferred track position {dx * 1000:.0f} mm is beyond the "
                     f"{end} track position {(lo if dx < lo else hi) * 1000:.0f} mm; ")
        seat = seat.at((float(np.clip(dx, lo, hi)), dz))
    h_point = seat.offset_point(r_pelvis, r_pelvis)
    heels: dict[str, tuple[float, float, float]] = {}
    if seat.heel_point is not None:
        right = np.asarray(seat.heel_point, dtype=float)
        left = (np.asarray(seat.left_heel_point, dtype=float)
                if seat.left_heel_point is not None else
                np.array([right[0], h_point[1] + left_hip[1], right[2]]))
    else:
        # Heels on the floor: the thighs lie along the cushion line, the shank reaches down
        # and forward from the knee to the ankle of a flat foot.
        out = []
        for side, hip_offset, foot in (("right", right_hip, right_foot),
                                       ("left", left_hip, left_foot)):
            knee = h_point + hip_offset + thigh * thigh_line
            drop = knee[2] - (seat.floor_height + foot[2])
            ahead = math.sqrt(shank ** 2 - drop ** 2) if shank > drop else 0.0
            if shank <= drop:
                note += (f"the {side} heel cannot reach the floor: the knee is "
                         f"{(drop + foot[2]) * 1000:.0f} mm above it; ")
            ankle = np.array([knee[0] + ahead, knee[1], seat.floor_height + foot[2]])
            out.append(ankle - foot)
        right, left = out
        if seat.left_heel_point is not None:
            left = np.asarray(seat.left_heel_point, dtype=float)
    heels["right_heel"] = _vec3(right)
    heels["left_heel"] = _vec3(left)
    return SeatPlacement(seat=seat, h_point=_vec3(h_point), heels=heels,
                         knee_angle=float(knee_angle), note=note.rstrip("; "))


def _axis(model: Model, segment: str) -> tuple[float, float, float]:
    tip = np.asarray(model.segment(segment).tip, dtype=float)
    return _vec3(tip / np.linalg.norm(tip))


def _sole_axis(model: Model, side: str) -> tuple[float, float, float]:
    """The heel → toe-tip direction in the foot's frame (the sole line)."""
    kin = Kinematics(model, np.zeros(model.n_dof))
    along = np.asarray(kin.position(f"{side}_toe_tip")) - np.asarray(kin.position(f"{side}_heel"))
    local = np.asarray(kin.orientation(f"{side}_foot")).T @ along
    return _vec3(local / np.linalg.norm(local))


def _initial(model: Model, placement: SeatPlacement, q0: np.ndarray | None) -> np.ndarray:
    """A seated starting posture: pelvis on the H-point, reclined with the backrest, hips and
    knees bent."""
    q = np.array(model.neutral if q0 is None else q0, dtype=float)
    seat = placement.seat
    kin0 = Kinematics(model, np.zeros(model.n_dof))
    h0 = np.asarray(kin0.position("h_point"))
    for k, name in enumerate(("pelvis_tx", "pelvis_ty", "pelvis_tz")):
        q[model.dof_index(name)] = placement.h_point[k] - h0[k]
    q[model.dof_index("pelvis_tilt")] = -seat.back_angle
    for side in ("right", "left"):
        q[model.dof_index(f"{side}_hip_flexion")] = math.radians(90.0) - seat.back_angle
        q[model.dof_index(f"{side}_knee_flexion")] = math.pi - placement.knee_angle
        if q0 is None:      # forearms forward over the thighs, clear of the cushion
            q[model.dof_index(f"{side}_shoulder_flexion")] = REST_SHOULDER_FLEXION
            q[model.dof_index(f"{side}_elbow_flexion")] = REST_ELBOW_FLEXION
    return np.clip(q, model.lower, model.upper)


def seated_problem(model: Model, seat: Seat, *, tasks: Sequence[Task] = (),
                   objectives: Sequence[Any] = (Discomfort(),),
                   free: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
                   initial: Any = None, obstacles: Sequence[Any] = (),
                   self_collision: bool = False, targets: Mapping[str, Any] | None = None,
                   look_at: Any = None, hands: Mapping[str, Any] | None = None,
                   knee_angle: float = PREFERRED_KNEE_ANGLE, head_upright: bool = True,
                   back_on_backrest: bool = True) -> tuple[PostureProblem, SeatPlacement]:
    """A posture problem that sits ``model`` in ``seat`` (plus the caller's own tasks).

    Args:
        model: The manikin.
        seat: The seat (a ``None`` track position is chosen by :func:`place_in_seat`).
        tasks, objectives, fixed, obstacles, self_collision, targets, look_at: As for
            :class:`~vitruvian.posture.PostureProblem`; the seat's tasks and obstacles are
            added to them.
        free: DOF groups free besides the seating ones (pelvis, spine, neck, legs); arms
            whose hand has a target are freed too.
        initial: Start posture; default a seated posture on the placement.
        hands: ``{point: (x, y, z)}`` [m]: hand points resting on surfaces (a palm on the
            steering wheel, an elbow on an armrest).
        knee_angle: Preferred knee included angle [rad] for the placement.
        head_upright: Keep the head's long axis vertical (eyes level).
        back_on_backrest: Lay the upper trunk along the backrest too; ``False`` keeps only
            the pelvis and lower trunk against it, so the upper body may lean forward (the
            spine's range) to reach a desk.

    Returns:
        ``(problem, placement)``.
    """
    placement = place_in_seat(model, seat, knee_angle=knee_angle)
    seat = placement.seat
    seat_tasks: list[Reach | Orientation] = [Reach("h_point", key="seat:h_point")]
    seat_targets: dict[str, Any] = {"seat:h_point": placement.h_point}
    for heel, point in placement.heels.items():
        seat_tasks.append(Reach(heel, key=f"seat:{heel}"))
        seat_targets[f"seat:{heel}"] = point
    back = _vec3(seat.back_direction)
    seat_tasks.append(Orientation("lower_trunk", axis=_axis(model, "lower_trunk"),
                                  direction=back, key="seat:lower_trunk"))
    if back_on_backrest:
        seat_tasks.append(Orientation("upper_trunk", axis=_axis(model, "upper_trunk"),
                                      direction=back, key="seat:upper_trunk"))
    if head_upright:
        seat_tasks.append(Orientation("head", axis=_axis(model, "head"),
                                      direction=(0.0, 0.0, 1.0), key="seat:head"))
    if seat.pedal_angle is not None:
        a = seat.pedal_angle
        right_dir: tuple[float, float, float] = (math.cos(a), 0.0, math.sin(a))
    else:
        right_dir = (1.0, 0.0, 0.0)
    for side, direction in (("right", right_dir), ("left", right_dir)):
        seat_tasks.append(Orientation(f"{side}_foot", axis=_sole_axis(model, side),
                                      direction=direction, key=f"seat:{side}_foot"))
    hand_targets = dict(hands or {})
    for hand in hand_targets:
        seat_tasks.append(Reach(hand, key=f"seat:{hand}"))
        seat_targets[f"seat:{hand}"] = hand_targets[hand]
    groups = ["pelvis", "spine", "neck", "right_leg", "left_leg"]
    for side in ("right", "left"):
        if any(p.startswith(side) for p in hand_targets):
            groups.append(f"{side}_arm")
    if free is not None:
        groups += [g for g in free if g not in groups]
    else:
        groups += [g for g in ("right_arm", "left_arm") if
                   any(isinstance(t, Reach) and t.point.startswith(g.split("_")[0])
                       for t in tasks) and g not in groups]
    q0 = None if initial is None else initial_posture(model, initial)
    problem = PostureProblem(
        model, [*seat_tasks, *tasks], objectives, free=groups, fixed=fixed,
        initial=_initial(model, placement, q0), obstacles=[*seat.obstacles(), *obstacles],
        self_collision=self_collision, targets={**seat_targets, **dict(targets or {})},
        look_at=look_at)
    return problem, placement


# ---------------------------------------------------------------------- task files
_Coordinate = Annotated[float, Field(ge=-100.0, le=100.0)]
_Vector3 = tuple[_Coordinate, _Coordinate, _Coordinate]
_Travel = tuple[Annotated[float, Field(ge=-1.0, le=1.0)], Annotated[float, Field(ge=-1.0, le=1.0)]]


class SeatSpec(BaseModel):
    """The ``seat:`` block of a task file (angles in degrees, lengths in metres).

    .. code-block:: yaml

        seat:
          h_point: [0.0, 0.37, 0.30]       # seat H-point (SgRP) at track position 0 [m]
          cushion_angle_deg: 14             # SAE J1100 A27
          back_angle_deg: 24                # SAE J1100 A40
          heel_point: [0.80, 0.20, 0.0]     # accelerator heel point (AHP) [m]; omit: floor
          pedal_angle_deg: 50               # SAE J1100 A47; omit: feet flat
          track_fore_aft: [-0.05, 0.25]     # seat travel from the design position [m]
          track_vertical: [0.0, 0.0]
          hands: {right_palm: [0.55, 0.20, 0.75]}   # hand points resting on surfaces [m]
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    h_point: _Vector3
    cushion_angle_deg: float = Field(default=14.0, ge=-10, le=40)
    back_angle_deg: float = Field(default=22.0, ge=-10, le=60)
    h_point_rise: float = Field(default=0.11, ge=0.02, le=0.30)
    h_point_setback: float = Field(default=0.11, ge=0.02, le=0.30)
    cushion_length: float = Field(default=0.40, ge=0.15, le=1.2)
    cushion_width: float = Field(default=0.50, ge=0.2, le=2.0)
    back_height: float = Field(default=0.62, ge=0.1, le=1.5)
    back_width: float = Field(default=0.50, ge=0.2, le=2.0)
    thickness: float = Field(default=0.08, ge=0.005, le=0.5)
    floor_height: float = Field(default=0.0, ge=-5.0, le=5.0)
    heel_point: _Vector3 | None = None
    left_heel_point: _Vector3 | None = None
    pedal_angle_deg: float | None = Field(default=None, ge=-10, le=85)
    track_fore_aft: _Travel = (0.0, 0.0)
    track_vertical: _Travel = (0.0, 0.0)
    track_position: _Travel | None = None
    hands: dict[str, _Vector3] = {}
    knee_angle_deg: float = Field(default=120.0, ge=60, le=180)
    head_upright: bool = True
    back_on_backrest: bool = True

    def build(self) -> Seat:
        """The :class:`Seat` this block describes."""
        return Seat(
            h_point=self.h_point, cushion_angle=math.radians(self.cushion_angle_deg),
            back_angle=math.radians(self.back_angle_deg), h_point_rise=self.h_point_rise,
            h_point_setback=self.h_point_setback, cushion_length=self.cushion_length,
            cushion_width=self.cushion_width, back_height=self.back_height,
            back_width=self.back_width, thickness=self.thickness,
            floor_height=self.floor_height, heel_point=self.heel_point,
            left_heel_point=self.left_heel_point,
            pedal_angle=None if self.pedal_angle_deg is None else
            math.radians(self.pedal_angle_deg),
            track_fore_aft=self.track_fore_aft, track_vertical=self.track_vertical,
            track_position=self.track_position)


def seat_spec(data: Any, where: str = "seat") -> SeatSpec:
    """Validate a ``seat:`` block (InputError naming the field otherwise)."""
    return validate(SeatSpec, data, where)


def seat_task_problem(data: Any, problem: PostureProblem, *, free: Sequence[str] | None,
                      fixed: Mapping[str, float] | None, initial: Any,
                      where: str = "seat") -> PostureProblem:
    """The task file's problem with its ``seat:`` block applied: the same tasks, objectives,
    obstacles and targets, plus the seating tasks and the seat's obstacles (see
    :func:`seated_problem`). ``free`` adds DOF groups to the seating ones."""
    spec = seat_spec(data, where)
    seated, _ = seated_problem(
        problem.model, spec.build(), tasks=problem.tasks, objectives=problem.objectives,
        free=free, fixed=fixed, initial=initial, obstacles=problem.obstacles,
        self_collision=problem.self_collision, targets=problem.default_targets,
        look_at=problem.look_at, hands=spec.hands,
        knee_angle=math.radians(spec.knee_angle_deg), head_upright=spec.head_upright,
        back_on_backrest=spec.back_on_backrest)
    return seated


__all__ = ["PREFERRED_KNEE_ANGLE", "REST_ELBOW_FLEXION", "REST_SHOULDER_FLEXION",
           "SHANK_INCLINATION", "THIGH_MARGIN", "Seat", "SeatPlacement", "SeatSpec",
           "import_trimesh", "place_in_seat", "seat_spec", "seat_task_problem", "seated_problem"]

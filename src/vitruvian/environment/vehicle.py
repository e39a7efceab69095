"""A vehicle package (driver's workstation) as parameters, and the meshes it implies.

Dimension names follow SAE J1100 (*Motor Vehicle Dimensions*) where a public name exists:
**SgRP** (seating reference point: the design H-point at the rearmost normal driving seat
position), **AHP** (accelerator heel point), **H30** (SgRP height above the AHP), **L53** (SgRP
to AHP, fore-aft), **A40** back angle, **A27** cushion angle, **A47** pedal plane angle, **W9**
steering wheel diameter, **A18** steering wheel angle (wheel plane from vertical), **W20** SgRP
lateral position. The frame is vitruvian's world frame (x forward, y to the driver's left,
z up, metres), not the SAE vehicle grid (x rearward); convert at the edge.

:meth:`VehicleLayout.seat` gives the driver's :class:`~vitruvian.environment.seating.Seat`
(with its track travel), :meth:`VehicleLayout.interior` the interior as a triangle mesh
(dashboard and instrument hood, A-pillars, roof, floor and toe board, door, centre console,
pedals) and :meth:`VehicleLayout.wheel_mesh` the steering wheel and column. They are simple
boxes, cylinders and a torus (``trimesh.creation``), enough for clearance, sight lines and
pictures; ``examples/workplaces/make_workplaces.py`` writes them to files.

:func:`reachable` clips a hand-reach test by the interior: a point counts as reachable when
it lies within the arm's length of the shoulder *and* the straight line from the shoulder to
it crosses no interior surface (a simplification of the arm's swept volume).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.environment.seating import Seat, import_trimesh
from vitruvian.errors import ProblemError
from vitruvian.geometry import as_vector3, rotation_y
from vitruvian.model import Model

Vec3 = tuple[float, float, float]
#: DEFAULT dashboard top above the floor [m] (the instrument hood rises 0.06 m above it).
DASH_TOP = 0.80


@dataclass(frozen=True)
class SteeringWheel:
    """A steering wheel: ``centre`` [m]; ``diameter`` (SAE J1100 W9) [m]; ``angle`` (A18, the
    wheel plane from vertical, top leaning forward) [rad]; ``grip`` rim radius [m]."""

    centre: Vec3
    diameter: float = 0.37
    angle: float = math.radians(23.0)
    grip: float = 0.016

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", as_vector3(self.centre, "steering wheel centre"))
        if not 0.2 <= self.diameter <= 0.6:
            raise ProblemError(f"steering wheel diameter {self.diameter!r} m is outside "
                               f"0.2–0.6 m. Were millimetres given?")
        if not 0.0 <= self.angle <= math.radians(80.0):
            raise ProblemError(f"steering wheel angle {math.degrees(self.angle):.4g}° is "
                               f"outside 0–80° from vertical.")

    @property
    def up(self) -> np.ndarray:
        """The wheel plane's 12-o'clock direction (3,)."""
        return np.array([math.sin(self.angle), 0.0, math.cos(self.angle)])

    @property
    def normal(self) -> np.ndarray:
        """The wheel axis, pointing at the driver (3,)."""
        return np.array([-math.cos(self.angle), 0.0, math.sin(self.angle)])

    def rim_point(self, clock_deg: float) -> np.ndarray:
        """The rim's centre line at a clock angle [deg] (0 top, 90 = 3 o'clock, the driver's
        right)."""
        t = math.radians(clock_deg)
        right = np.array([0.0, -1.0, 0.0])
        return np.asarray(self.centre) + self.diameter / 2 * (math.cos(t) * self.up
                                                              + math.sin(t) * right)

    def grip_points(self, clock_deg: float = 60.0, palm_offset: float = 0.04
                    ) -> dict[str, tuple[float, float, float]]:
        """Palm targets for both hands at ``clock_deg`` either side of the top (60 = "ten to
        two"), ``palm_offset`` [m] in front of the rim towards the driver (the palm's surface
        on the rim, not its centre inside it)."""
        out = {}
        for side, clock in (("right", clock_deg), ("left", -clock_deg)):
            x, y, z = (float(v) for v in self.rim_point(clock) + palm_offset * self.normal)
            out[f"{side}_palm"] = (x, y, z)
        return out


@dataclass(frozen=True)
class VehicleLayout:
    """A driver's package (see the module docstring for the SAE J1100 names).

    Args:
        sgrp: Seating reference point [m].
        h30: SgRP height above the AHP [m].
        l53: SgRP to AHP fore-aft distance [m].
        accelerator_lateral: The AHP's lateral offset from the SgRP (negative: to the right)
            [m].
        back_angle, cushion_angle, pedal_angle: A40, A27, A47 [rad].
        track_fore_aft, track_vertical: Seat travel from the SgRP position [m].
        wheel: The steering wheel.
        console_control: The top centre of a rotary knob on the centre console [m].
        cushion_length: The seat cushion's depth [m].
    """

    sgrp: Vec3 = (0.0, 0.37, 0.30)
    h30: float = 0.30
    l53: float = 0.80
    accelerator_lateral: float = -0.17
    back_angle: float = math.radians(24.0)
    cushion_angle: float = math.radians(14.0)
    pedal_angle: float = math.radians(50.0)
    track_fore_aft: tuple[float, float] = (-0.05, 0.25)
    track_vertical: tuple[float, float] = (0.0, 0.0)
    wheel: SteeringWheel = SteeringWheel(centre=(0.38, 0.37, 0.68))
    console_control: Vec3 = (0.38, 0.06, 0.50)
    cushion_length: float = 0.38

    def __post_init__(self) -> None:
        object.__setattr__(self, "sgrp", as_vector3(self.sgrp, "vehicle sgrp"))
        object.__setattr__(self, "console_control",
                           as_vector3(self.console_control, "vehicle console_control"))
        for name, lo, hi in (("h30", 0.05, 1.0), ("l53", 0.3, 1.5)):
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ProblemError(f"vehicle {name} {value!r} m is outside {lo:g}–{hi:g} m "
                                   f"(SAE J1100 {name.upper()}). Were millimetres given?")

    @property
    def ahp(self) -> np.ndarray:
        """The accelerator heel point (3,) [m]."""
        x, y, z = self.sgrp
        return np.array([x + self.l53, y + self.accelerator_lateral, z - self.h30])

    @property
    def floor_height(self) -> float:
        return float(self.ahp[2])

    def seat(self) -> Seat:
        """The driver's seat: H-point at the SgRP, track travel, right heel on the AHP."""
        return Seat(h_point=self.sgrp, cushion_angle=self.cushion_angle,
                    back_angle=self.back_angle, cushion_length=self.cushion_length,
                    floor_height=self.floor_height, heel_point=tuple(self.ahp),
                    pedal_angle=self.pedal_angle, track_fore_aft=self.track_fore_aft,
                    track_vertical=self.track_vertical)

    @property
    def dash_x(self) -> float:
        """The dashboard's rear face, x [m] (DEFAULT 0.30 m ahead of the wheel centre)."""
        return float(self.wheel.centre[0] + 0.30)

    @property
    def instrument_cluster(self) -> tuple[float, float, float]:
        """The centre of the instrument cluster [m]: on the dashboard's rear face under the
        hood, in front of the driver (a sight-line target)."""
        return (self.dash_x - 0.005, float(self.sgrp[1]), self.floor_height + DASH_TOP - 0.05)

    # ---------------------------------------------------------------- meshes
    def interior(self) -> Any:
        """The interior except the seat and the wheel, as one trimesh [m]."""
        trimesh = import_trimesh()
        x0, y0, _ = self.sgrp
        floor = self.floor_height
        ahp = self.ahp
        parts = []

        def box(centre: Any, size: Any, rotation: np.ndarray | None = None) -> None:
            T = np.eye(4)
            if rotation is not None:
                T[:3, :3] = rotation
            T[:3, 3] = centre
            parts.append(trimesh.creation.box(extents=size, transform=T))

        front = ahp[0] + 0.30                                     # toe board foot
        # floor pan and toe board (inclined 45° up towards the firewall)
        box((x0 + 0.25, 0.0, floor - 0.02), (front - x0 + 0.9, 1.5, 0.04))
        box((front + 0.10, 0.0, floor + 0.14), (0.04, 1.5, 0.42), rotation_y(math.radians(45.0)))
        # dashboard, instrument hood and the cross-car beam under it
        dash_x = self.dash_x
        box((dash_x + 0.15, 0.0, floor + DASH_TOP - 0.13), (0.30, 1.46, 0.26))
        box((dash_x - 0.02, y0, floor + DASH_TOP + 0.03), (0.16, 0.42, 0.06))  # hood
        # A-pillars and roof
        for side in (1.0, -1.0):
            a = np.array([dash_x + 0.25, side * 0.70, floor + 0.86])
            b = np.array([x0 + 0.25, side * 0.66, floor + 1.22])
            parts.append(trimesh.creation.cylinder(radius=0.035, segment=[a, b], sections=12))
        box((x0 - 0.05, 0.0, floor + 1.25), (0.95, 1.40, 0.03))
        # driver's door with armrest
        box((x0 + 0.15, y0 + 0.40, floor + 0.55), (1.10, 0.05, 0.70))
        box((x0 + 0.05, y0 + 0.34, floor + 0.45), (0.35, 0.08, 0.05))
        # centre console
        cx, cy, cz = self.console_control
        box((cx - 0.10, cy - 0.06, (floor + cz - 0.03) / 2), (0.70, 0.20, cz - 0.03 - floor))
        parts.append(trimesh.creation.cylinder(radius=0.025, segment=[
            (cx, cy, cz - 0.05), (cx, cy, cz)], sections=16))    # the rotary knob, top at cz
        # pedals: accelerator pad along the pedal plane, brake pad to its left
        u = np.array([math.cos(self.pedal_angle), 0.0, math.sin(self.pedal_angle)])
        pad = ahp + 0.17 * u + 0.012 * np.array([math.sin(self.pedal_angle), 0.0,
                                      -math.cos(self.pedal_angle)])
        box(tuple(pad), (0.20, 0.07, 0.01), rotation_y(-self.pedal_angle))
        brake = ahp + np.array([0.0, 0.17, 0.0]) + 0.22 * u + np.array([0.0, 0.0, 0.03])
        box(tuple(brake), (0.06, 0.10, 0.08), rotation_y(-self.pedal_angle))
        return trimesh.util.concatenate(parts)

    def wheel_mesh(self) -> Any:
        """Steering wheel (rim, hub, three spokes) and column, as one trimesh [m]."""
        trimesh = import_trimesh()
        w = self.wheel
        R = np.column_stack([np.cross(w.up, w.normal), w.up, w.normal])  # torus z = axis
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, w.centre
        rim = trimesh.creation.torus(major_radius=w.diameter / 2, minor_radius=w.grip,
                                     major_sections=48, minor_sections=10)
        rim.apply_transform(T)
        centre = np.asarray(w.centre)
        hub = trimesh.creation.cylinder(radius=0.07, segment=[centre - 0.01 * w.normal,
                                                              centre + 0.03 * w.normal],
                                        sections=24)
        parts = [rim, hub]
        for clock in (90.0, 180.0, 270.0):
            end = w.rim_point(clock)
            parts.append(trimesh.creation.cylinder(radius=0.012, segment=[centre, end],
                                                   sections=8))
        column_end = centre - 0.34 * w.normal
        parts.append(trimesh.creation.cylinder(radius=0.035, segment=[centre, column_end],
                                               sections=16))
        return trimesh.util.concatenate(parts)


def reachable(model: Model, q: Any, points: Any, mesh: Any, *, side: str = "right",
              margin: float = 0.0, tolerance: float = 0.02) -> np.ndarray:
    """Which points the hand can reach at posture ``q`` with the interior in the way.

    A point is reachable when it lies within the arm's length (shoulder → index tip, arm
    straight) of the shoulder, less ``margin`` [m], and the shoulder→point segment crosses no
    triangle of ``mesh``.

    Args:
        model: The manikin.
        q: Its posture (n_dof,) (e.g. seated), [rad, m].
        points: (k, 3) [m].
        mesh: The interior (trimesh, MeshObstacle or (vertices, faces)).
        side: "right" or "left".
        margin: Reach reduction [m].
        tolerance: A crossing closer than this to the point [m] does not count (the point
            sits on the surface of the control it stands for).

    Returns:
        (k,) bool.
    """
    from vitruvian.environment.sightlines import first_hits
    from vitruvian.kinematics import Kinematics

    if side not in ("right", "left"):
        raise ProblemError(f"side {side!r} is not known; expected right or left.")
    P = np.atleast_2d(np.asarray(points, dtype=float))
    if P.shape[1] != 3 or not np.all(np.isfinite(P)):
        raise ProblemError(f"reach points must be finite, shape (k, 3) [m]; got {P.shape}.")
    straight = Kinematics(model, np.zeros(model.n_dof))
    arm = float(np.linalg.norm(np.asarray(straight.position(f"{side}_index_tip"))
                               - np.asarray(straight.position(f"{side}_shoulder"))))
    shoulder = np.asarray(Kinematics(model, np.asarray(q, dtype=float))
                          .position(f"{side}_shoulder"))
    line = P - shoulder
    length = np.linalg.norm(line, axis=1)
    within = length <= arm - margin
    clear = np.ones(len(P), dtype=bool)
    if np.any(within & (length > 1e-9)):
        idx = np.flatnonzero(within & (length > 1e-9))
        hits = first_hits(shoulder, line[idx], mesh)
        clear[idx] = hits >= length[idx] - tolerance
    return within & clear


__all__ = ["SteeringWheel", "VehicleLayout", "reachable"]

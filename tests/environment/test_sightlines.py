"""Sight lines, the vehicle layout and the example workplaces: ray casting against closed-form
ray–box intersections, obscuration of a half-covered cone, reach clipped by a wall, the SAE
package dimensions, and the generated meshes read back through the mesh-obstacle reader."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import vitruvian as vt
from vitruvian.environment.sightlines import cone_directions, first_hits, sight_lines
from vitruvian.environment.vehicle import SteeringWheel, VehicleLayout, reachable
from vitruvian.errors import ProblemError

trimesh = pytest.importorskip("trimesh")
ROOT = Path(__file__).resolve().parents[2]


def _slab(origin, direction, lo, hi) -> float:
    """Closed-form ray/axis-aligned-box entry distance (Kay & Kajiya slabs); inf if missed."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - origin) / direction, (hi - origin) / direction
    near = np.nanmax(np.minimum(t1, t2))
    far = np.nanmin(np.maximum(t1, t2))
    if far < max(near, 0.0):
        return math.inf
    return near if near > 0 else far


def test_first_hits_match_closed_form_ray_box_intersections(rng):
    lo, hi = np.array([0.4, -0.2, 0.1]), np.array([0.9, 0.3, 0.6])
    box = trimesh.creation.box(extents=hi - lo)
    box.apply_translation((lo + hi) / 2)
    origins = rng.uniform(-0.5, 0.0, size=(200, 3))
    aims = rng.uniform(lo - 0.3, hi + 0.3, size=(200, 3))    # about half of them hit
    directions = aims - origins
    hits = first_hits(origins, directions, box)
    unit = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    expected = np.array([_slab(o, d, lo, hi) for o, d in zip(origins, unit, strict=True)])
    assert np.isfinite(expected).sum() > 40 and np.isinf(expected).sum() > 40
    np.testing.assert_array_equal(np.isinf(hits), np.isinf(expected))
    np.testing.assert_allclose(hits[np.isfinite(hits)], expected[np.isfinite(expected)],
                               atol=1e-9)


def test_cone_directions_fill_the_cone_around_the_axis():
    axis = np.array([1.0, 2.0, -0.5])
    dirs = cone_directions(axis, math.radians(2.0), 61)
    angles = np.arccos(np.clip(dirs @ (axis / np.linalg.norm(axis)), -1, 1))
    assert angles[0] == pytest.approx(0.0, abs=1e-12)
    assert angles.max() == pytest.approx(math.radians(2.0), rel=1e-6)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0)


def test_a_wall_over_half_the_cone_obscures_half_of_it():
    eye, target = np.zeros(3), (1.0, 0.0, 0.0)
    # a wall at x = 0.5 covering y > 0.0005 only: the central line passes just beside it
    wall = trimesh.creation.box(extents=(0.01, 0.5, 0.5))
    wall.apply_translation((0.5, 0.2505, 0.0))
    line = sight_lines(eye, {"t": target}, wall, cone_half_angle=math.radians(3.0),
                       rays=401)["t"]
    assert line.visible and math.isinf(line.blocked_at)
    assert line.obscured_fraction == pytest.approx(0.5, abs=0.03)
    full = trimesh.creation.box(extents=(0.01, 0.5, 0.5))
    full.apply_translation((0.5, 0.0, 0.0))
    blocked = sight_lines(eye, {"t": target}, full)["t"]
    assert not blocked.visible and blocked.obscured_fraction == 1.0
    assert blocked.blocked_at == pytest.approx(0.495, abs=1e-9)
    # a target in front of the wall is seen whatever lies behind it
    near = sight_lines(eye, {"near": (0.3, 0.0, 0.0)}, full)["near"]
    assert near.visible and near.obscured_fraction == 0.0


def test_reach_is_clipped_by_a_wall_between_shoulder_and_point():
    model = vt.Model.from_anthropometry()
    q = model.neutral
    from vitruvian.kinematics import Kinematics

    kin = Kinematics(model, q)
    shoulder = np.asarray(kin.position("right_shoulder"))
    straight = Kinematics(model, np.zeros(model.n_dof))
    arm = np.linalg.norm(np.asarray(straight.position("right_index_tip"))
                         - np.asarray(straight.position("right_shoulder")))
    points = shoulder + np.array([[0.5 * arm, 0, 0], [0.95 * arm, 0, 0], [1.05 * arm, 0, 0],
                                  [0, -0.5 * arm, 0]])
    far_wall = trimesh.creation.box(extents=(0.01, 0.3, 0.3))
    far_wall.apply_translation(shoulder + np.array([3.0, 0, 0]))
    np.testing.assert_array_equal(reachable(model, q, points, far_wall),
                                  [True, True, False, True])
    wall = trimesh.creation.box(extents=(0.01, 0.3, 0.3))
    wall.apply_translation(shoulder + np.array([0.3 * arm, 0, 0]))
    np.testing.assert_array_equal(reachable(model, q, points, wall),
                                  [False, False, False, True])


def test_vehicle_layout_dimensions_and_wheel_grips():
    car = VehicleLayout(sgrp=(0.0, 0.37, 0.30), h30=0.28, l53=0.85)
    np.testing.assert_allclose(car.ahp, [0.85, 0.37 + car.accelerator_lateral, 0.02])
    seat = car.seat()
    assert seat.heel_point == pytest.approx(tuple(car.ahp))
    assert seat.floor_height == pytest.approx(0.02)
    wheel = car.wheel
    grips = wheel.grip_points(clock_deg=60.0, palm_offset=0.0)
    right, left = np.array(grips["right_palm"]), np.array(grips["left_palm"])
    centre = np.array(wheel.centre)
    for p in (right, left):
        assert np.linalg.norm(p - centre) == pytest.approx(wheel.diameter / 2)
        assert (p - centre) @ wheel.normal == pytest.approx(0.0, abs=1e-12)
    assert right[1] < centre[1] < left[1] and right[2] == pytest.approx(left[2])
    # 60° from the top: a quarter of the diameter above the centre along the wheel plane
    assert (right - centre) @ wheel.up == pytest.approx(wheel.diameter / 4)
    rim = car.wheel_mesh()
    radial = np.linalg.norm(np.cross(np.asarray(rim.vertices) - centre, wheel.normal), axis=1)
    assert radial.max() == pytest.approx(wheel.diameter / 2 + wheel.grip, rel=1e-3)


@pytest.mark.parametrize("kwargs, words", [
    ({"h30": 300.0}, "millimetres"),
    ({"l53": 0.1}, "L53"),
])
def test_bad_vehicle_dimensions_are_refused(kwargs, words):
    with pytest.raises(ProblemError, match=words):
        VehicleLayout(**kwargs)


def test_bad_wheel_and_sight_line_inputs_are_refused():
    with pytest.raises(ProblemError, match="diameter"):
        SteeringWheel(centre=(0.4, 0.0, 0.7), diameter=370.0)
    wall = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    with pytest.raises(ProblemError, match="at the eye"):
        sight_lines((0.0, 0.0, 0.0), {"t": (0.0, 0.0, 0.0)}, wall)
    with pytest.raises(ProblemError, match="cone_half_angle"):
        sight_lines((0.0, 0.0, 0.0), {"t": (1.0, 0.0, 0.0)}, wall, cone_half_angle=1.0)
    with pytest.raises(ProblemError, match="triangle mesh"):
        sight_lines((0.0, 0.0, 0.0), {"t": (1.0, 0.0, 0.0)}, object())


def test_generated_workplaces_read_back_in_their_units(tmp_path):
    import importlib.util

    from vitruvian.io.mesh_files import read_mesh

    spec = importlib.util.spec_from_file_location(
        "make_workplaces", ROOT / "examples" / "workplaces" / "make_workplaces.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    written = module.main(["--out", str(tmp_path)])
    assert {p.name for p in written} == {"car_interior.glb", "car_wheel.glb", "office_desk.stl"}
    for path in written:
        assert path.stat().st_size < 200_000
        committed = ROOT / "examples" / "workplaces" / path.name
        units = "mm" if path.suffix == ".stl" else None
        v_new, f_new = read_mesh(path, units=units)
        v_old, f_old = read_mesh(committed, units=units)
        np.testing.assert_allclose(v_new, v_old, atol=1e-6)      # the committed files are current
        assert len(f_new) == len(f_old) > 100
    v, _ = read_mesh(tmp_path / "office_desk.stl", units="mm")
    assert v[:, 2].max() == pytest.approx(module.SHELF[0][2] + module.SHELF[1][2] / 2)
    v, _ = read_mesh(tmp_path / "car_wheel.glb")
    car = VehicleLayout()
    assert np.linalg.norm(v.mean(0) - np.array(car.wheel.centre)) < 0.2

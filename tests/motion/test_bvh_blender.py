"""The BVH of ``vitruvian motion --bvh`` plays in Blender: imported with ``bpy`` (in a
subprocess), its frames, frame rate, pose-bone positions and landmarks match vitruvian's own
kinematics. Also re-read here with an independent BVH reader (scipy's Euler angles)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from tests.blender_support import run_probe
from typer.testing import CliRunner

import vitruvian as vt
from vitruvian.cli import app
from vitruvian.errors import InputError
from vitruvian.io.bvh import euler_angles, euler_matrix, to_bvh
from vitruvian.kinematics import Kinematics
from vitruvian.motion import read_motion

ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "examples" / "motion" / "reach_21dof.yaml"
# vitruvian world (x anterior, y left, z up) → Blender after a BVH import with the default
# axes (Forward -Z, Up Y): BVH (x left, y up, z front) → Blender (x, -z, y): (y, -x, z)
TO_BLENDER = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
TOLERANCE = 1e-3   # [m]


@pytest.fixture(scope="module")
def motion(tmp_path_factory):
    """The seed's 21-DOF reach through the real CLI: (model, MotionData, bvh path)."""
    folder = tmp_path_factory.mktemp("bvh")
    out, bvh = folder / "motion.json", folder / "motion.bvh"
    result = CliRunner().invoke(app, ["motion", str(TASK), "-o", str(out), "--bvh", str(bvh)])
    assert result.exit_code in (0, 1) and out.exists() and bvh.exists(), \
        (result.output, result.exception)
    model = vt.Model.from_anthropometry(sex="male", percentile=50)   # the task's human
    return model, read_motion(out), bvh


def _read_bvh(text: str):
    """A small independent BVH reader: joints (name, parent, offset, channels), end sites,
    frame time and the motion table."""
    header, motion = text.split("MOTION")
    joints, ends, stack, last = [], {}, [], None
    tokens = header.split("\n")
    for line in tokens:
        words = line.split()
        if not words:
            continue
        if words[0] in ("ROOT", "JOINT"):
            last = {"name": words[1], "parent": stack[-1] if stack else None}
            joints.append(last)
        elif words[0] == "End":
            last = {"end_of": stack[-1]}
        elif words[0] == "OFFSET":
            offset = np.array([float(w) for w in words[1:4]])
            if "end_of" in last:
                ends[last["end_of"]] = offset
            else:
                last["offset"] = offset
        elif words[0] == "CHANNELS":
            last["channels"] = words[2:]
        elif words[0] == "{":
            stack.append(last.get("name", "end"))
        elif words[0] == "}":
            stack.pop()
    lines = motion.strip().splitlines()
    count = int(lines[0].split(":")[1])
    frame_time = float(lines[1].split(":")[1])
    table = np.array([[float(v) for v in line.split()] for line in lines[2:]])
    return joints, ends, count, frame_time, table


def _bvh_world(joints, ends, row):
    """World transforms [cm, BVH axes] of every joint, and End Site positions, of one frame."""
    world, tips, column = {}, {}, 0
    for joint in joints:
        T = np.eye(4)
        T[:3, 3] = joint["offset"]
        positions = {}
        order, angles = "", []
        for channel in joint["channels"]:
            value = row[column]
            column += 1
            if channel.endswith("position"):
                positions[channel[0]] = value
            else:
                order += channel[0]
                angles.append(value)
        if positions:       # the root's position channels are absolute (Blender's reading)
            T[:3, 3] = [positions.get(a, 0.0) for a in "XYZ"]
        T[:3, :3] = Rotation.from_euler(order, angles, degrees=True).as_matrix()  # intrinsic
        parent = joint["parent"]
        world[joint["name"]] = (world[parent] if parent else np.eye(4)) @ T
        if joint["name"] in ends:
            tips[joint["name"]] = world[joint["name"]][:3, :3] @ ends[joint["name"]] + \
                world[joint["name"]][:3, 3]
    return world, tips


def test_an_independent_bvh_reader_reproduces_the_joint_positions(motion):
    model, data, bvh = motion
    joints, ends, count, frame_time, table = _read_bvh(bvh.read_text())
    C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])   # world → BVH
    assert count == len(data.times) == len(table) == 43
    assert frame_time == pytest.approx(1.0 / 42, rel=1e-7)
    assert joints[0]["name"] == "pelvis" and len(joints) == len(model.segments)
    pelvis0 = Kinematics(model, np.zeros(model.n_dof)).segment_pose("pelvis")[:3, 3]
    np.testing.assert_allclose(joints[0]["offset"] / 100, C @ pelvis0, atol=1e-8)  # rest pose
    kin = Kinematics(model, data.q)
    worst = 0.0
    for j in range(count):
        world, tips = _bvh_world(joints, ends, table[j])
        for k, seg in enumerate(model.segments):
            T = kin.segment_pose(k)[j]
            worst = max(worst, np.abs(world[seg.name][:3, 3] / 100 - C @ T[:3, 3]).max())
            if seg.name in tips:
                tip = T[:3, :3] @ seg.tip + T[:3, 3]
                worst = max(worst, np.abs(tips[seg.name] / 100 - C @ tip).max())
            # the joint frames themselves: BVH rotation = C R_world C^T
            assert np.allclose(world[seg.name][:3, :3], C @ T[:3, :3] @ C.T, atol=1e-6)
    assert worst < 1e-6


def test_euler_angles_reproduce_any_rotation_including_gimbal_lock():
    rng = np.random.default_rng(7)
    rotations = list(Rotation.random(300, random_state=3).as_matrix())
    for order in ("XZY", "YXZ"):
        for middle in (90.0, -90.0, 89.999999, -89.9999):
            rotations += [euler_matrix(order, (a, middle, c))
                          for a, c in rng.uniform(-180, 180, (20, 2))]
        for R in rotations:
            angles = euler_angles(R, order)
            assert abs(angles[1]) <= 90.0 + 1e-9
            np.testing.assert_allclose(euler_matrix(order, angles), R, atol=1e-12)
            np.testing.assert_allclose(
                Rotation.from_euler(order, angles, degrees=True).as_matrix(), R, atol=1e-12)
    with pytest.raises(InputError, match="Euler order 'ZYX' is not supported"):
        euler_angles(np.eye(3), "ZYX")


def test_bvh_export_rejects_uneven_times_and_wrong_shapes(motion):
    model, data, _ = motion
    times = data.times.copy()
    times[5] += 0.004
    with pytest.raises(InputError, match="evenly spaced.*Frame Time"):
        to_bvh(model, times, data.q)
    with pytest.raises(InputError, match=r"q has shape \(43, 3\); expected \(frames, 105\)"):
        to_bvh(model, data.times, data.q[:, :3])
    with pytest.raises(InputError, match=r"times has shape \(42,\); expected \(43,\)"):
        to_bvh(model, data.times[:-1], data.q)
    with pytest.raises(InputError, match="increase strictly"):
        to_bvh(model, data.times[::-1], data.q)


@pytest.fixture(scope="module")
def blender(motion, tmp_path_factory):
    """What Blender makes of the BVH: frames 1 (the start), 11, 22, 33 and 43 (the end)."""
    _, _, bvh = motion
    out = tmp_path_factory.mktemp("blender") / "bvh.json"
    return run_probe("bvh", bvh, out, "--frames", "1,11,22,33,43")


def test_blender_imports_every_frame_at_the_motions_frame_rate(motion, blender):
    _, data, _ = motion
    assert blender["blender"].startswith(("4.", "5."))
    assert blender["action_range"] == [1.0, float(len(data.times))]     # 43 frames from 1
    fps = blender["fps"] / blender["fps_base"]
    assert fps == pytest.approx(1.0 / np.diff(data.times).mean(), rel=1e-6)   # 42 fps
    assert blender["fps"] == 42


def test_blender_pose_bones_and_landmarks_match_vitruvians_kinematics(motion, blender):
    model, data, _ = motion
    kin = Kinematics(model, data.q)
    zero = Kinematics(model, np.zeros(model.n_dof))
    assert set(blender["rest"]) == set(model.segment_names)
    assert all(blender["parents"][s.name] == s.parent_segment for s in model.segments)
    rest = {name: np.array(m) for name, m in blender["rest"].items()}
    leaves = {s.parent_segment for s in model.segments}
    errors = {"head": 0.0, "tip": 0.0, "landmark": 0.0}
    for sample in blender["frames"]:
        j = int(sample["frame"]) - 1                      # Blender frame 1 = motion frame 0
        bones = sample["bones"]
        for k, seg in enumerate(model.segments):
            T = kin.segment_pose(k)[j]
            head = TO_BLENDER @ T[:3, 3]
            errors["head"] = max(errors["head"],
                                 np.linalg.norm(np.array(bones[seg.name]["head"]) - head))
            if seg.name not in leaves:                    # an End Site: the tail is the tip
                tip = TO_BLENDER @ (T[:3, :3] @ seg.tip + T[:3, 3])
                errors["tip"] = max(errors["tip"],
                                    np.linalg.norm(np.array(bones[seg.name]["tail"]) - tip))
        # landmarks: each bone moves its rest-posture (zero posture) points rigidly
        for name in model.landmark_names:
            landmark = model.landmark(name)
            segment = landmark.segment
            D = np.array(bones[segment]["matrix"]) @ np.linalg.inv(rest[segment])
            p0 = np.append(TO_BLENDER @ np.asarray(zero.position(name)), 1.0)
            expected = TO_BLENDER @ data.landmarks[name][j]
            errors["landmark"] = max(errors["landmark"], np.linalg.norm((D @ p0)[:3] - expected))
    assert max(errors.values()) < TOLERANCE, errors
    # the hand really moves to the target: frame 43 has the index tip at the task's target
    end = blender["frames"][-1]
    tip_bone = end["bones"]["right_index_distal"]
    assert np.linalg.norm(np.array(tip_bone["tail"]) - TO_BLENDER @ (0.45, -0.25, 1.20)) < 2e-3


def test_blender_shows_a_standing_figure_facing_minus_y(blender):
    """With the default axes the body stands on z = 0 (feet lowest, head highest) and faces
    Blender's front view (−y): the toes are in front of the heels."""
    rest = blender["frames"][0]["bones"]
    z = {name: bone["head"][2] for name, bone in rest.items()}
    assert max(z, key=z.get) == "head" or z["head"] > z["neck"] > z["pelvis"] > z["right_shank"]
    assert min(z.values()) == pytest.approx(min(z["right_toes"], z["left_toes"],
                                                z["right_foot"], z["left_foot"]), abs=0.05)
    assert rest["right_toes"]["head"][1] < rest["right_foot"]["head"][1]   # toes towards -y
    assert rest["left_thigh"]["head"][0] > rest["right_thigh"]["head"][0]  # left towards +x
    assert math.isclose(rest["head"]["tail"][2], 1.75, abs_tol=0.1)        # 50th male


def test_the_bvh_text_has_no_negative_zeros(motion):
    _, _, bvh = motion
    assert not re.search(r"(?<![\d.])-0\.0+(?![\d])", bvh.read_text())

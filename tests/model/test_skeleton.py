from __future__ import annotations

import numpy as np
import pytest

import vitruvian as vt
from vitruvian.errors import LimitError, ModelError, UnknownNameError
from vitruvian.model import Dof


def test_full_body_has_over_100_dofs_and_the_named_groups(full_body):
    assert full_body.n_dof >= 100
    sizes = {name: len(members) for name, members in full_body.groups.items()}
    assert sizes["spine"] == 12 and sizes["pelvis"] == 6
    assert sizes["right_arm"] == sizes["left_arm"] == 9
    assert sizes["right_hand"] == sizes["left_hand"] == 25
    assert sizes["right_leg"] == sizes["left_leg"] == 7
    assert sum(sizes.values()) == full_body.n_dof
    # each DOF belongs to exactly one group
    members = [d for group in full_body.groups.values() for d in group]
    assert sorted(members) == sorted(full_body.dof_names)


def test_hand_has_the_santos_25_dof_layout(full_body):
    hand = full_body.group("right_hand")
    per_ray = {ray: sum(1 for d in hand if d.startswith(f"right_{ray}_"))
               for ray in ("thumb", "index", "middle", "ring", "little")}
    assert per_ray == {"thumb": 5, "index": 4, "middle": 4, "ring": 6, "little": 6}


def test_required_landmarks_exist(full_body):
    required = ["head_top", "eye_mid", "c7", "h_point", "seat_contact", "back_contact"]
    for side in ("right", "left"):
        required += [f"{side}_{n}" for n in ("index_tip", "thumb_tip", "middle_tip", "ring_tip",
                                             "little_tip", "wrist", "elbow", "shoulder", "hip",
                                             "knee", "ankle", "heel", "toe_tip")]
    assert set(required) <= set(full_body.landmark_names)


def test_dof_names_are_lower_snake_case(full_body):
    for name in full_body.dof_names:
        assert name == name.lower() and " " not in name and "-" not in name
    assert "right_elbow_flexion" in full_body.dof_names
    assert "right_index_mcp_abduction" in full_body.dof_names
    assert "lumbar_lateral_bending" in full_body.dof_names
    assert "pelvis_tx" in full_body.dof_names


def test_neutral_posture_is_within_limits_and_away_from_arm_limits(full_body):
    assert np.all(full_body.lower <= full_body.neutral)
    assert np.all(full_body.neutral <= full_body.upper)
    for name in full_body.group("spine") + full_body.group("right_hand"):
        dof = full_body.dof(name)
        span = dof.upper - dof.lower
        assert min(dof.neutral - dof.lower, dof.upper - dof.neutral) >= 0.2 * span - 1e-12, name


def test_fingertip_reach_scales_with_hand_length():
    base = vt.Model.from_anthropometry(stature=1.75, body_mass=75, hand_length=0.18)
    big = vt.Model.from_anthropometry(stature=1.75, body_mass=75, hand_length=0.21)
    q = np.zeros(base.n_dof)
    def reach(model):
        lm = vt.kinematics.landmark_positions(model, q)
        return np.linalg.norm(lm["right_middle_tip"] - lm["right_wrist"])
    # Buchholz et al. (1992): middle MCP at 0.446 HL, phalanges 0.266 + 0.170 + 0.108 HL.
    assert reach(base) == pytest.approx(0.990 * 0.18, rel=1e-9)
    assert reach(big) / reach(base) == pytest.approx(0.21 / 0.18, rel=1e-9)


def test_fingers_flex_toward_the_palm(full_body):
    q = np.zeros(full_body.n_dof)
    straight = vt.kinematics.position(full_body, q, "right_index_tip")
    q[full_body.dof_index("right_index_mcp_flexion")] = np.radians(60)
    bent = vt.kinematics.position(full_body, q, "right_index_tip")
    # the right palm faces the thigh (+y) at the zero posture
    assert bent[1] - straight[1] > 0.03


def test_positive_angles_are_the_same_anatomical_motion_on_both_sides(full_body):
    for motion, landmark, axis, sign in (("shoulder_flexion", "elbow", 0, +1),
                                         ("hip_flexion", "knee", 0, +1),
                                         ("knee_flexion", "ankle", 0, -1)):
        for side in ("right", "left"):
            q = np.zeros(full_body.n_dof)
            before = vt.kinematics.position(full_body, q, f"{side}_{landmark}")
            q[full_body.dof_index(f"{side}_{motion}")] = 0.5
            after = vt.kinematics.position(full_body, q, f"{side}_{landmark}")
            assert sign * (after[axis] - before[axis]) > 0.05, (side, motion)
    for side, outward in (("right", -1), ("left", +1)):
        q = np.zeros(full_body.n_dof)
        q[full_body.dof_index(f"{side}_shoulder_abduction")] = 0.5
        assert outward * (vt.kinematics.position(full_body, q, f"{side}_elbow")[1]
                          - vt.kinematics.position(full_body, np.zeros(full_body.n_dof),
                                                   f"{side}_elbow")[1]) > 0.05


def test_unknown_segment_suggests_the_close_name(full_body):
    with pytest.raises(UnknownNameError, match=r"Did you mean 'right_hand'"):
        full_body.segment("rihgt_hand")


def test_out_of_limit_joint_is_rejected_unless_clamped(full_body):
    with pytest.raises(LimitError, match="right_elbow_flexion.*outside its limits"):
        full_body.state_from_joints({"right_elbow_flexion": 3.0})
    state = full_body.state_from_joints({"right_elbow_flexion": 3.0}, clamp=True)
    assert state.q[full_body.dof_index("right_elbow_flexion")] == full_body.dof(
        "right_elbow_flexion").upper


def test_limits_given_in_degrees_are_caught():
    with pytest.raises(ModelError, match="degrees"):
        Dof(name="x", group="g", joint="x", kind="revolute", parent=-1, T_parent_base=np.eye(4),
            theta_offset=0, d=0, a=0, alpha=0, lower=90.0, upper=-90.0, neutral=0.0)


def test_state_arrays_are_read_only(full_body):
    state = full_body.neutral_state()
    with pytest.raises(ValueError):
        state.q[0] = 1.0
    with pytest.raises(ValueError):
        full_body.lower[0] = 1.0


def test_models_pickle_for_parallel_workers(full_body):
    import pickle

    copy = pickle.loads(pickle.dumps(full_body))
    assert copy.dof_names == full_body.dof_names
    q = full_body.neutral
    np.testing.assert_array_equal(vt.kinematics.position(copy, q, "left_thumb_tip"),
                                  vt.kinematics.position(full_body, q, "left_thumb_tip"))

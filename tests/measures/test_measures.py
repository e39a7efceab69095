"""Each measure against a separately written plain-Python reference, and its derivatives."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest
from tests.conftest import random_postures

from vitruvian import kinematics, measures
from vitruvian.measures.core import acuity

# Reference values of Q(r) = (0.5 sin(5 r + 1.571) + 0.5)^100 (Abdel-Malek & Arora 2013, Eq. 3.16).
Q_TABLE = [(0.0, 1.000), (0.01, 0.9389), (0.02, 0.7779), (0.05, 0.2082), (0.10, 1.797e-3),
           (0.15, 5.50e-7), (0.20, 4.50e-12)]


def test_joint_limit_penalty_matches_the_published_table(full_body):
    i = full_body.dof_index("right_elbow_flexion")
    lower, upper = full_body.lower[i], full_body.upper[i]
    for r, expected in Q_TABLE:
        q = np.array(full_body.neutral)
        q[i] = upper - r * (upper - lower)
        value = measures.joint_limit_penalty(full_body, q, dofs=[i])[0]
        assert value == pytest.approx(expected, rel=2e-3, abs=1e-15)


def _reference_discomfort(model, q, dofs):
    # Abdel-Malek & Arora 2013 Eqs. 3.13–3.16, Table 3.3 weights, written out by hand.
    total = 0.0
    for i in dofs:
        dof = model.dofs[i]
        if "clavicle" in dof.name:
            gamma = 1e8
        elif dof.group in ("spine", "neck", "pelvis", "right_leg", "left_leg"):
            gamma = 1e4
        else:
            gamma = 1.0
        span = dof.upper - dof.lower
        dn = (q[i] - dof.neutral) / span
        qu = (0.5 * math.sin(5.0 * (dof.upper - q[i]) / span + 1.571) + 0.5) ** 100
        ql = (0.5 * math.sin(5.0 * (q[i] - dof.lower) / span + 1.571) + 0.5) ** 100
        total += (gamma * dn**2 + 1e6 * qu + 1e6 * ql) / 1e6
    return total


def test_measures_equal_plain_python_references(full_body, rng):
    chain = full_body.group_indices(["spine", "right_arm"])
    for q in random_postures(full_body, rng, 5):
        assert measures.discomfort(full_body, q, dofs=chain) == pytest.approx(
            _reference_discomfort(full_body, q, chain), rel=1e-12)
        ref_jd = sum(((q[i] - full_body.neutral[i]) / (full_body.upper[i] - full_body.lower[i]))
                     ** 2 for i in chain)
        assert measures.joint_displacement(full_body, q, dofs=chain) == pytest.approx(ref_jd,
                                                                                      rel=1e-12)
        q0 = random_postures(full_body, rng, 1)[0]
        ref_effort = sum(((q[i] - q0[i]) / (full_body.upper[i] - full_body.lower[i])) ** 2
                         for i in chain)
        assert measures.effort(full_body, q, q0, dofs=chain) == pytest.approx(ref_effort,
                                                                              rel=1e-12)
        # potential energy: lumped segment masses, squared changes of m g h
        poses, neutral = (kinematics.segment_poses(full_body, x) for x in (q, full_body.neutral))
        ref_pe = 0.0
        for seg in full_body.segments:
            if seg.mass > 0:
                h = (poses[seg.name][:3, :3] @ seg.com + poses[seg.name][:3, 3])[2]
                h0 = (neutral[seg.name][:3, :3] @ seg.com + neutral[seg.name][:3, 3])[2]
                ref_pe += (seg.mass * 9.81 * (h - h0)) ** 2
        assert measures.delta_potential_energy(full_body, q) == pytest.approx(ref_pe, rel=1e-10)
        # vision: angle between the head's forward axis and the eye→target line
        target = np.array([1.2, 0.4, 1.3])
        eye = kinematics.position(full_body, q, "eye_mid")
        forward = kinematics.orientation(full_body, q, "head")[:, 0]
        cos_beta = forward @ (target - eye) / np.linalg.norm(target - eye)
        neck = [full_body.dof_index(n) for n in full_body.group("neck")]
        penalty = sum(
            (0.5 * math.sin(5 * (full_body.upper[i] - q[i])
                            / (full_body.upper[i] - full_body.lower[i])
                            + 1.571) + 0.5) ** 100
            + (0.5 * math.sin(5 * (q[i] - full_body.lower[i])
                              / (full_body.upper[i] - full_body.lower[i])
                              + 1.571) + 0.5) ** 100 for i in neck)
        tilt = full_body.dof_index("neck_lateral_bending")
        tilt_term = ((q[tilt] - full_body.neutral[tilt]) /
                     (full_body.upper[tilt] - full_body.lower[tilt])) ** 2
        expected = 1 - math.exp(-7 * (1 - cos_beta) ** 2) + penalty + tilt_term
        assert measures.vision(full_body, q, target) == pytest.approx(expected, rel=1e-10)


def test_acuity_matches_the_reference_table():
    for beta_deg, expected in ((0, 1.000), (20, 0.975), (30, 0.882), (45, 0.549), (60, 0.174)):
        assert acuity(math.radians(beta_deg)) == pytest.approx(expected, abs=1.5e-3)


@pytest.mark.parametrize("name", ["discomfort", "joint_displacement", "delta_potential_energy",
                                  "vision"])
def test_symbolic_gradient_and_hessian_match_finite_differences(full_body, rng, name):
    chain = full_body.group_indices(["spine", "right_arm"])
    x = casadi.SX.sym("x", len(chain))
    q_sym = casadi.SX(full_body.neutral)
    for k, i in enumerate(chain):
        q_sym[int(i)] = x[k]
    target = np.array([0.9, -0.3, 1.2])

    def value(q):
        if name == "vision":
            return measures.vision(full_body, q, target)
        if name == "delta_potential_energy":
            return measures.delta_potential_energy(full_body, q)
        return getattr(measures, name)(full_body, q, dofs=chain)

    f = casadi.Function("f", [x], [value(q_sym), casadi.gradient(value(q_sym), x),
                                   casadi.hessian(value(q_sym), x)[0]])
    q = random_postures(full_body, rng, 1)[0]
    # stay away from the steep limit penalties so that differences are well conditioned
    lo, hi = full_body.lower[chain], full_body.upper[chain]
    x0 = np.clip(q[chain], lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo))
    full = np.array(full_body.neutral)

    def numeric(xv):
        full[chain] = xv
        return float(value(full))

    v, grad, hess = (np.array(o.full()) for o in f(x0))
    v = float(v[0, 0])
    assert v == pytest.approx(numeric(x0), rel=1e-12, abs=1e-15)
    h = 1e-6
    fd_grad = np.array([(numeric(x0 + h * e) - numeric(x0 - h * e)) / (2 * h)
                        for e in np.eye(len(chain))])
    np.testing.assert_allclose(grad.ravel(), fd_grad, rtol=1e-5, atol=1e-7 * max(1, abs(v)))
    h = 1e-4
    g = casadi.Function("g", [x], [casadi.gradient(value(q_sym), x)])
    fd_hess = np.column_stack([(g(x0 + h * e).full() - g(x0 - h * e).full()).ravel() / (2 * h)
                               for e in np.eye(len(chain))])
    np.testing.assert_allclose(hess, fd_hess, rtol=1e-4, atol=1e-6 * max(1, np.abs(hess).max()))

r"""A smooth surrogate of the RULA posture score, for posture prediction.

RULA (McAtamney & Corlett 1993) scores each body part by the band its angle falls in (upper
arm 20°/45°/90°, elbow 60°/100°, wrist 0°/15°, neck 10°/20°/extension, trunk 0°/20°/60°) and
adds +1 flags (abducted, shoulder raised, side-bent, deviated). The bands are steps, so their
gradient is zero almost everywhere. This module replaces each step at a threshold θ₀ by a
logistic step

.. math:: \sigma\!\left(\frac{\theta - \theta_0}{w}\right), \qquad
          \sigma(x) = \frac{1}{1 + e^{-x}},

with a width :math:`w` (default 3°), and sums the smoothed part scores of both arms (upper
arm, lower arm, wrist) and of the neck and trunk. Far from every threshold each term equals
the RULA part score; the sum grows with the grand score because Tables A–C increase with each
part score. It is written once for numbers and CasADi symbols, with the same angle
definitions as :func:`vitruvian.ergonomics.angles.posture_angles` (a test checks they agree),
so posture prediction can minimise it:

>>> import vitruvian as vt
>>> from vitruvian.ergonomics.objective import RulaSurrogate, rula_surrogate
>>> model = vt.Model.from_anthropometry()
>>> round(rula_surrogate(model, model.neutral), 2)   # 10 parts ≥ 1; straight elbows score 2
13.38
>>> problem = vt.posture.PostureProblem(
...     model, [vt.posture.Reach("right_index_tip")],
...     [RulaSurrogate(weight=1.0), vt.posture.JointDisplacement(weight=0.01)],
...     free=["spine", "right_arm"])                                    # doctest: +SKIP
>>> result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})  # doctest: +SKIP

The legs score (supported, balanced) does not depend on a standing reach and is left out;
the +1 for muscle use and the force score do not depend on the posture either.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.errors import ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.measures import Measure
from vitruvian.model import Model

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class RulaBands:
    """The RULA band thresholds [deg] the surrogate smooths (McAtamney & Corlett 1993, Fig. 1)
    and the DEFAULT flag thresholds (10°; the paper leaves them to the observer).

    Attributes:
        neutral_deg: Half-width of the "neutral" wrist, the "erect" trunk and the
            not-yet-extended neck [deg].
        flag_deg: Twisted, side-bent, abducted, shoulder raised, wrist deviated above this.
        midline_margin_m, out_to_side_margin_m: The lower-arm +1 flags [m] (wrist across
            the mid-sagittal plane; wrist lateral to the shoulder centre).
        twist_mid_range: Share of the pronation range that counts as mid-range.
        width_deg, width_m: Width w of each logistic step [deg] (angles), [m] (distances),
            and [deg × 0.01] for the twist fraction; smaller is closer to the step.
    """

    upper_arm_deg: tuple[float, float, float] = (20.0, 45.0, 90.0)
    upper_arm_extension_deg: float = 20.0
    elbow_deg: tuple[float, float] = (60.0, 100.0)
    wrist_deg: float = 15.0
    neck_deg: tuple[float, float] = (10.0, 20.0)
    trunk_deg: tuple[float, float] = (20.0, 60.0)
    neutral_deg: float = 5.0
    flag_deg: float = 10.0
    midline_margin_m: float = 0.0
    out_to_side_margin_m: float = 0.05
    twist_mid_range: float = 0.5
    width_deg: float = 3.0
    width_m: float = 0.01

    def __post_init__(self) -> None:
        if not (self.width_deg > 0 and self.width_m > 0):
            raise ProblemError(f"widths {self.width_deg!r} deg and {self.width_m!r} m must be "
                               f"positive.")
        for f in fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, tuple) else (value,)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
                raise ProblemError(f"RULA band {f.name} = {value!r}: expected numbers [deg].")


def _sigmoid(x: Any) -> Any:
    if B.is_symbolic(x):
        return 0.5 + 0.5 * casadi.tanh(0.5 * x)
    return 0.5 + 0.5 * np.tanh(0.5 * x)


def _atan2(y: Any, x: Any) -> Any:
    return casadi.atan2(y, x) if B.is_symbolic(y) or B.is_symbolic(x) else np.arctan2(y, x)


def _acos(x: Any) -> Any:
    return casadi.acos(x) if B.is_symbolic(x) else np.arccos(x)


def _vec(v: Any) -> Any:
    return v if B.is_symbolic(v) else np.asarray(v, dtype=float).reshape(3)


def _dot(a: Any, b: Any) -> Any:
    if B.is_symbolic(a) or B.is_symbolic(b):
        return casadi.dot(a, b)
    return float(np.dot(a, b))


def _cross(a: Any, b: Any) -> Any:
    if B.is_symbolic(a) or B.is_symbolic(b):
        return casadi.cross(a, b)
    return np.cross(a, b)


def _unit(v: Any) -> Any:
    return v / B.sqrt(_dot(v, v))


def _column(R: Any, j: int) -> Any:
    return R[:, j] if B.is_symbolic(R) else np.asarray(R)[:, j]


def _plane_angle(v: Any, reference: Any, toward: Any) -> Any:
    return _atan2(_dot(v, toward), _dot(v, reference))


def _vertical_in_plane(normal: Any) -> Any:
    up = casadi.DM([0.0, 0.0, 1.0]) if B.is_symbolic(normal) else np.array([0.0, 0.0, 1.0])
    return _unit(up - _dot(up, normal) * normal)


def _twist_about_z(R: Any) -> Any:
    """Twist [rad] about z of the swing–twist split of R (as in angles.py)."""
    return _atan2(R[1, 0] - R[0, 1], R[0, 0] + R[1, 1])


def _soft_abs(x: Any, eps: float = 0.05) -> Any:
    """√(x² + ε²): |x| with a round bottom, ε²/(2|x|) above |x| (ε in the unit of x)."""
    return B.sqrt(x * x + eps * eps)


def rula_angles(model: Model, q: Any) -> dict[str, Any]:
    """The angles [deg] the RULA surrogate reads, for numbers (n_dof,) or CasADi symbols.

    Same definitions as :func:`vitruvian.ergonomics.angles.posture_angles` (module docstring
    there; a test checks they agree): trunk flexion and lateral bend in the pelvis planes,
    trunk and neck twist, neck flexion and side bend against the trunk axis, upper-arm
    flexion (sagittal projection, −90°…270°: its branch cut at −90° is the one
    non-smooth place) and abduction (the angle out of the trunk sagittal plane), elbow
    included angle, wrist-to-midline and wrist-to-shoulder distances, and the wrist
    flexion/deviation, pronation and clavicle elevation DOFs.
    """
    kin = Kinematics(model, q)
    T_pelvis = kin.segment_pose("pelvis")
    T_thorax = kin.segment_pose("upper_thorax")
    R_pelvis, R_thorax = B.rotation(T_pelvis), B.rotation(T_thorax)
    l5s1 = _vec(T_pelvis[:3, 3])
    c7t1 = _vec(T_thorax[:3, 3])
    t = _unit(c7t1 - l5s1)
    x_p, y_p = _vec(_column(R_pelvis, 0)), _vec(_column(R_pelvis, 1))
    up_s = _vertical_in_plane(y_p)
    up_f = _vertical_in_plane(x_p)
    out: dict[str, Any] = {
        "trunk_flexion_deg": _DEG * _plane_angle(t, up_s, _cross(y_p, up_s)),
        "trunk_lateral_bend_deg": _DEG * _plane_angle(t, up_f, _cross(x_p, up_f)),
    }
    x_t = _vec(_column(R_thorax, 0))
    e_fwd = _unit(x_t - _dot(x_t, t) * t)
    e_left = _cross(t, e_fwd)
    h = _unit(_vec(kin.position("head_top")) - c7t1)
    out["neck_flexion_deg"] = _DEG * _plane_angle(h, t, e_fwd)
    out["neck_lateral_bend_deg"] = _DEG * _plane_angle(h, t, -e_left)
    R_head = kin.orientation("head")
    tr = (lambda M: M.T) if B.is_symbolic(R_thorax) else (lambda M: np.asarray(M).T)
    out["trunk_twist_deg"] = _DEG * _twist_about_z(B.matmul(tr(R_pelvis), R_thorax))
    out["neck_twist_deg"] = _DEG * _twist_about_z(B.matmul(tr(R_thorax), R_head))
    for side, outward in (("right", -1.0), ("left", 1.0)):
        shoulder = _vec(kin.position(f"{side}_shoulder"))
        elbow = _vec(kin.position(f"{side}_elbow"))
        wrist = _vec(kin.position(f"{side}_wrist"))
        u, f = _unit(elbow - shoulder), _unit(wrist - elbow)
        # flexion in [-90°, 270°): up and back is overhead flexion (as in angles.py)
        flexion = _plane_angle(u, -t, e_fwd)
        if B.is_symbolic(flexion):
            flexion = casadi.if_else(flexion < -0.5 * math.pi, flexion + 2 * math.pi, flexion)
        elif flexion < -0.5 * math.pi:
            flexion = flexion + 2 * math.pi
        out[f"upper_arm_flexion_deg_{side}"] = _DEG * flexion
        # abduction: the angle of the arm out of the trunk sagittal plane
        in_plane = B.sqrt(_dot(u, t) ** 2 + _dot(u, e_fwd) ** 2)
        out[f"upper_arm_abduction_deg_{side}"] = _DEG * _atan2(_dot(u, outward * e_left),
                                                               in_plane)
        # elbow: 180° − included angle = angle between u and f; clip away from ±1 for acos'
        c = _dot(u, f)
        c = casadi.fmin(casadi.fmax(c, -1 + 1e-9), 1 - 1e-9) if B.is_symbolic(c) else \
            float(np.clip(c, -1 + 1e-9, 1 - 1e-9))
        out[f"elbow_flexion_deg_{side}"] = _DEG * _acos(c)
        out[f"hand_across_midline_m_{side}"] = -outward * _dot(wrist - c7t1, e_left)
        out[f"hand_out_to_side_m_{side}"] = _dot(wrist - shoulder, outward * e_left)
        pronation = model.dofs[model.dof_index(f"{side}_forearm_pronation")]
        i = model.dof_index(pronation.name)
        out[f"wrist_twist_fraction_{side}"] = (q[i] - pronation.lower) / \
            (pronation.upper - pronation.lower)
        for quantity, dof in (("wrist_flexion_deg", "wrist_flexion"),
                              ("wrist_deviation_deg", "wrist_deviation"),
                              ("shoulder_elevation_deg", "clavicle_elevation")):
            i = model.dof_index(f"{side}_{dof}")
            value = q[i] - (model.dofs[i].neutral if dof == "clavicle_elevation" else 0.0)
            out[f"{quantity}_{side}"] = _DEG * value
    return out


def rula_part_surrogates(angles: Mapping[str, Any], bands: RulaBands = RulaBands()
                         ) -> dict[str, Any]:
    """Smoothed RULA part scores from :func:`rula_angles` (numbers or symbols).

    Keys: ``upper_arm_right``, ``lower_arm_right``, ``wrist_right``, ``wrist_twist_right``,
    the same for ``_left``, ``neck`` and ``trunk`` (the RULA part keys but ``legs``). Each
    tends to the RULA part score (with its adjustments) away
    from the thresholds.
    """
    w = bands.width_deg

    def step(x: Any, threshold: float, width: float = w) -> Any:   # 0 below, 1 above
        return _sigmoid((x - threshold) / width)

    out: dict[str, Any] = {}
    for side in ("right", "left"):
        flexion = angles[f"upper_arm_flexion_deg_{side}"]
        a1, a2, a3 = bands.upper_arm_deg
        out[f"upper_arm_{side}"] = (1 + step(flexion, a1) + step(flexion, a2) + step(flexion, a3)
                                    + step(-flexion, bands.upper_arm_extension_deg)
                                    + step(angles[f"upper_arm_abduction_deg_{side}"],
                                           bands.flag_deg)
                                    + step(angles[f"shoulder_elevation_deg_{side}"],
                                           bands.flag_deg))
        elbow = angles[f"elbow_flexion_deg_{side}"]
        low, high = bands.elbow_deg
        # +1 across the midline or out to the side: a smooth "or" of the two flags
        across = step(angles[f"hand_across_midline_m_{side}"], bands.midline_margin_m,
                      bands.width_m)
        lateral = step(angles[f"hand_out_to_side_m_{side}"], bands.out_to_side_margin_m,
                       bands.width_m)
        out[f"lower_arm_{side}"] = (1 + step(-elbow, -low) + step(elbow, high)
                                    + 1 - (1 - across) * (1 - lateral))
        wrist = _soft_abs(angles[f"wrist_flexion_deg_{side}"])
        out[f"wrist_{side}"] = (1 + step(wrist, bands.neutral_deg) + step(wrist, bands.wrist_deg)
                                + step(_soft_abs(angles[f"wrist_deviation_deg_{side}"]),
                                       bands.flag_deg))
        off_middle = _soft_abs(angles[f"wrist_twist_fraction_{side}"] - 0.5, 0.002)
        out[f"wrist_twist_{side}"] = 1 + step(off_middle, 0.5 * bands.twist_mid_range,
                                              0.01 * w)
    neck = angles["neck_flexion_deg"]
    n1, n2 = bands.neck_deg
    out["neck"] = (1 + step(neck, n1) + step(neck, n2) + 3 * step(-neck, bands.neutral_deg)
                   + step(_soft_abs(angles["neck_lateral_bend_deg"]), bands.flag_deg)
                   + step(_soft_abs(angles["neck_twist_deg"]), bands.flag_deg))
    trunk = angles["trunk_flexion_deg"]
    t1, t2 = bands.trunk_deg
    out["trunk"] = (1 + step(_soft_abs(trunk), bands.neutral_deg) + step(trunk, t1)
                    + step(trunk, t2)
                    + step(_soft_abs(angles["trunk_lateral_bend_deg"]), bands.flag_deg)
                    + step(_soft_abs(angles["trunk_twist_deg"]), bands.flag_deg))
    return out


_FUNCTIONS: dict[tuple[int, RulaBands], casadi.Function] = {}


def rula_surrogate(model: Model, q: Any, bands: RulaBands = RulaBands()) -> Any:
    """The smooth RULA surrogate: the sum of :func:`rula_part_surrogates` (no unit).

    Args:
        model: The full-body model.
        q: Joint values (n_dof,) [rad, m] (or (n_frames, n_dof)), or CasADi symbols (n_dof,).
        bands: Thresholds and step width.

    Returns:
        A CasADi expression for symbols; a float (or (n_frames,) array) for numbers.
    """
    if B.is_symbolic(q) and not isinstance(q, casadi.DM):
        parts = rula_part_surrogates(rula_angles(model, q), bands)
        return sum(parts.values(), casadi.SX(0) if isinstance(q, casadi.SX) else casadi.MX(0))
    key = (id(model), bands)
    if key not in _FUNCTIONS:
        x = casadi.SX.sym("q", model.n_dof)
        _FUNCTIONS[key] = casadi.Function("rula_surrogate", [x],
                                          [rula_surrogate(model, x, bands)])
    Q = np.asarray(q, dtype=float)
    if Q.ndim == 1:
        return float(_FUNCTIONS[key](Q))
    return np.array(_FUNCTIONS[key].map(len(Q))(Q.T)).ravel()


@dataclass(frozen=True)
class RulaSurrogate(Measure):
    """Posture-prediction objective: the smooth RULA surrogate (:func:`rula_surrogate`).

    Combine it with a small joint-displacement or discomfort term to break ties on the
    plateaus between thresholds, e.g. ``[RulaSurrogate(1.0), JointDisplacement(0.01)]``.
    """

    bands: RulaBands = RulaBands()
    name: ClassVar[str] = "rula_surrogate"

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return rula_surrogate(model, q, self.bands)


__all__ = ["RulaBands", "RulaSurrogate", "rula_angles", "rula_part_surrogates",
           "rula_surrogate"]

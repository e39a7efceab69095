"""The five Santos measures: joint displacement, effort, delta potential energy, discomfort,
vision. Formulas and constants: Abdel-Malek et al. (2006), §3.1.2 and Eqs. 5–6; Abdel-Malek &
Arora (2013), Eqs. 3.13–3.16 and Table 3.3, for discomfort. Choices of ours are listed in
docs/assumptions.md."""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.errors import ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

DISCOMFORT_G = 1.0e6           # penalty scale G (Abdel-Malek & Arora 2013, Eq. 3.13)
VISION_ACUITY_FACTOR = 7.0     # Abdel-Malek et al. 2006, Eq. 6 (Kim et al. 2004)
GRAVITY = 9.81                 # [m/s²]

# Discomfort region weights γ (Abdel-Malek & Arora 2013, Table 3.3): spine 1e4, clavicle 1e8,
# arm (shoulder, elbow, forearm, wrist) 1. DEFAULT for the regions the table does not cover:
# hands 1 (like the arm), neck 1e4 and legs 1e4 (like the spine), pelvis 1e4.
_REGION_WEIGHTS = {"spine": 1e4, "neck": 1e4, "pelvis": 1e4, "right_leg": 1e4, "left_leg": 1e4,
                   "right_arm": 1.0, "left_arm": 1.0, "right_hand": 1.0, "left_hand": 1.0}


def discomfort_region_weight(model: Model, dof_index: int) -> float:
    """γ_i of one DOF (clavicle DOFs 1e8; otherwise by group, see ``_REGION_WEIGHTS``)."""
    dof = model.dofs[dof_index]
    if "clavicle" in dof.joint:
        return 1e8
    return _REGION_WEIGHTS.get(dof.group, 1.0)


def _select(model: Model, q: Any,
            dofs: Sequence[int] | np.ndarray | None) -> tuple[Any, np.ndarray]:
    """The chosen DOFs' values (numeric (..., k) or a CasADi column) and their indices."""
    indices = np.arange(model.n_dof) if dofs is None else np.asarray(dofs, dtype=int)
    if B.is_symbolic(q):
        q = casadi.vec(q)
        return casadi.vertcat(*[q[int(i)] for i in indices]), indices
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != model.n_dof:
        raise ProblemError(f"q has shape {q.shape}; expected (..., {model.n_dof}).")
    return q[..., indices], indices


def _sum(x: Any) -> Any:
    return casadi.sum1(x) if B.is_symbolic(x) else np.sum(x, axis=-1)


def joint_displacement(model: Model, q: Any, *, weights: Any = None,
                       dofs: Sequence[int] | np.ndarray | None = None) -> Any:
    r"""Joint displacement from the neutral posture (Abdel-Malek et al. 2006, Eq. 5):
    :math:`f = \sum_i w_i (q_i - q_i^N)^2`.

    Args:
        q: Joint values (..., n_dof) [rad] or CasADi.
        weights: w_i per selected DOF; default 1/Δ_i² (Δ_i = range; DEFAULT, see assumptions),
            which makes the measure dimensionless.
        dofs: DOF indices to sum over (default all).
    """
    x, idx = _select(model, q, dofs)
    span = model.upper[idx] - model.lower[idx]
    w = 1.0 / span**2 if weights is None else np.asarray(weights, dtype=float)
    return _sum(w * (x - model.neutral[idx]) ** 2)


def effort(model: Model, q: Any, q_initial: Any, *, weights: Any = None,
           dofs: Sequence[int] | np.ndarray | None = None) -> Any:
    r"""Effort: displacement from the initial posture, :math:`\sum_i w_i (q_i - q_i^0)^2`
    (Abdel-Malek et al. 2006, §3.1.2); weights as :func:`joint_displacement`. With ``q_initial``
    equal to the neutral posture this *is* :func:`joint_displacement`; it differs only for
    another start.

    Args:
        q_initial: The starting posture (n_dof,) [rad] (numbers or CasADi).
    """
    x, idx = _select(model, q, dofs)
    x0, _ = _select(model, q_initial, idx)
    span = model.upper[idx] - model.lower[idx]
    w = 1.0 / span**2 if weights is None else np.asarray(weights, dtype=float)
    return _sum(w * (x - x0) ** 2)


def delta_potential_energy(model: Model, q: Any) -> Any:
    r"""Delta potential energy (Abdel-Malek et al. 2006, §3.1.2): segments as lumped masses,
    :math:`f = \sum_k (m_k g \Delta h_k)^2` [J²], Δh_k the rise of segment k's centre of mass
    above its height in the neutral posture. DEFAULT lumps: every segment with mass.
    """
    kin = Kinematics(model, q)
    neutral = Kinematics(model, model.neutral)
    total = None
    for k, seg in enumerate(model.segments):
        if seg.mass <= 0:
            continue
        height = B.transform_point(kin.segment_pose(k), seg.com)
        dz = (height[2] if B.is_symbolic(height) else height[..., 2]) - \
            float(B.transform_point(neutral.segment_pose(k), seg.com)[2])
        term = (seg.mass * GRAVITY * dz) ** 2
        total = term if total is None else total + term
    return total


def joint_limit_penalty(model: Model, q: Any, *,
                        dofs: Sequence[int] | np.ndarray | None = None) -> Any:
    r"""Per-DOF Marler joint-limit penalties QU_i + QL_i (Abdel-Malek & Arora 2013, Eqs.
    3.13–3.16), each in [0, 1]:
    :math:`Q(r) = (0.5 \sin(5 r + 1.571) + 0.5)^{100}` with r the normalised distance to the
    limit. Returns (..., k) or a CasADi column."""
    x, idx = _select(model, q, dofs)
    lower, upper = model.lower[idx], model.upper[idx]
    span = upper - lower
    r_upper = (upper - x) / span
    r_lower = (x - lower) / span
    return (0.5 * B.sin(5.0 * r_upper + 1.571) + 0.5) ** 100 + \
        (0.5 * B.sin(5.0 * r_lower + 1.571) + 0.5) ** 100


def discomfort(model: Model, q: Any, *,
               dofs: Sequence[int] | np.ndarray | None = None) -> Any:
    r"""Discomfort (Yang et al. 2004; Abdel-Malek & Arora 2013 Eqs. 3.13–3.16):

    .. math:: f = \frac{1}{G}\sum_i \left[\gamma_i (\Delta q_i^{norm})^2 + G\,QU_i + G\,QL_i\right]

    with :math:`\Delta q^{norm}_i = (q_i - q_i^N)/(q_i^U - q_i^L)`, G = 1e6 and the region
    weights γ of :func:`discomfort_region_weight`. Dimensionless; each limit penalty adds
    between 0 and 1.

    Args:
        dofs: DOF indices to sum over (default all; posture problems use the free DOFs).
    """
    x, idx = _select(model, q, dofs)
    span = model.upper[idx] - model.lower[idx]
    gamma = np.array([discomfort_region_weight(model, int(i)) for i in idx])
    displacement = gamma * ((x - model.neutral[idx]) / span) ** 2 / DISCOMFORT_G
    return _sum(displacement + joint_limit_penalty(model, q, dofs=idx))


def _sight_cosine(model: Model, q: Any, target: Any) -> Any:
    """cos β between the head's forward axis (x at q = 0) and the eye→target line."""
    kin = Kinematics(model, q)
    eye = kin.position("eye_mid")
    forward = B.column(kin.orientation("head"), 0)
    if B.is_symbolic(eye) or B.is_symbolic(target):
        tgt = casadi.vec(target) if B.is_symbolic(target) else casadi.DM(target)
        to_target = tgt - eye
        return casadi.dot(forward, to_target) / casadi.norm_2(to_target)
    to_target = np.asarray(target, dtype=float) - eye
    return np.sum(forward * to_target, axis=-1) / np.linalg.norm(to_target, axis=-1)


def line_of_sight_angle(model: Model, q: Any, target: Any) -> Any:
    """Angle β [rad] between the line of sight (the head's forward axis, x at q = 0) and the
    line from the mid-eye point to ``target`` [m] (Abdel-Malek et al. 2006, §3.1.2)."""
    cosine = _sight_cosine(model, q, target)
    if B.is_symbolic(cosine):
        return casadi.acos(casadi.fmin(casadi.fmax(cosine, -1.0), 1.0))
    return np.arccos(np.clip(cosine, -1.0, 1.0))


def acuity(beta: Any) -> Any:
    """Visual acuity exp(−7 (1 − cos β)²) (Abdel-Malek et al. 2006, Eq. 6, as we read it; Kim et
    al. 2004)."""
    if B.is_symbolic(beta):
        return casadi.exp(-VISION_ACUITY_FACTOR * (1 - casadi.cos(beta)) ** 2)
    return np.exp(-VISION_ACUITY_FACTOR * (1 - np.cos(beta)) ** 2)


NECK_TILT_DOF = "neck_lateral_bending"   # rotation about the axis normal to the face


def vision(model: Model, q: Any, target: Any) -> Any:
    r"""Vision measure (Abdel-Malek et al. 2006, §3.1.2; DEFAULT equal weights):

    .. math:: f = (1 - f_{acuity}(\beta)) + \sum_{i \in neck} (QU_i + QL_i)
              + (\Delta q_{tilt}^{norm})^2

    Args:
        target: The point looked at [m], world frame (numbers or CasADi).
    """
    neck = [model.dof_index(name) for name in model.group("neck")]
    tilt = model.dof_index(NECK_TILT_DOF)
    x_tilt, _ = _select(model, q, [tilt])
    span = model.upper[tilt] - model.lower[tilt]
    tilt_term = ((x_tilt - model.neutral[tilt]) / span) ** 2
    tilt_term = tilt_term[0] if B.is_symbolic(tilt_term) else tilt_term[..., 0]
    cosine = _sight_cosine(model, q, target)
    exp = casadi.exp if B.is_symbolic(cosine) else np.exp
    return (1 - exp(-VISION_ACUITY_FACTOR * (1 - cosine) ** 2)) + \
        _sum(joint_limit_penalty(model, q, dofs=neck)) + tilt_term


# ---------------------------------------------------------------------------- the protocol
@dataclass(frozen=True)
class Measure(abc.ABC):
    """Base of every weighted measure a problem minimises (Marler & Arora 2004: a weighted
    sum of measures).

    A subclass is a frozen dataclass with a class-level ``name`` (the task-file key and the
    name in ``result.costs``) and one method, :meth:`value`, that builds the measure from the
    posture: numbers for ``q`` of shape ``(..., n_dof)``, a CasADi expression for a symbolic
    ``q``, from one code path (write it with :mod:`vitruvian.kinematics` and the functions of
    :mod:`vitruvian.measures`). Keep it symbolic: the solvers take exact derivatives of it.
    :func:`register_measure` makes it known to task files by name.

    Attributes:
        weight: Weight of the measure in the objective (positive).
        name: The measure's name (class attribute).
        solver_scale: Internal factor that brings the measure's curvature near 1 for the
            solver (class attribute); reported objectives and costs are unscaled.

    >>> from dataclasses import dataclass
    >>> import vitruvian as vt
    >>> @dataclass(frozen=True)
    ... class HandHeight(vt.measures.Measure):
    ...     name = "hand_height"
    ...     def value(self, model, q, *, dofs, q_initial, look_at):
    ...         return vt.kinematics.position(model, q, "right_index_tip")[2]
    >>> model = vt.Model.from_anthropometry()
    >>> round(float(HandHeight().value(model, model.neutral, dofs=None, q_initial=None,
    ...                                look_at=None)), 2) > 0
    True
    """

    weight: float = 1.0
    name: ClassVar[str] = ""
    solver_scale: ClassVar[float] = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.weight, bool) or not isinstance(self.weight, (int, float)) \
                or not self.weight > 0 or not np.isfinite(self.weight):
            raise ProblemError(f"weight of {self.name!r} must be a positive number; got "
                               f"{self.weight!r}.")

    @abc.abstractmethod
    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        """The measure at posture ``q`` (numbers or CasADi).

        Args:
            model: The model.
            q: Joint values (..., n_dof) or a CasADi column (n_dof, 1) [rad or m].
            dofs: Indices of the DOFs the measure is taken over (a problem's free DOFs), or
                None for all.
            q_initial: The initial (reference) posture (n_dof,) [rad or m]; symbolic in an
                NLP (a parameter).
            look_at: The point looked at [m], world frame; symbolic in an NLP.
        """


#: Every measure known by name (task files, ``measure_class``): name -> class.
MEASURES: dict[str, type[Measure]] = {}


def register_measure(cls: type[Measure]) -> type[Measure]:
    """Make a :class:`Measure` subclass known by its ``name`` (usable as a decorator).

    Raises:
        ProblemError: the class has no name, or another class has that name.
    """
    if not isinstance(cls, type) or not issubclass(cls, Measure) or not cls.name:
        raise ProblemError(f"{cls!r} is not a Measure subclass with a 'name'.")
    known = MEASURES.get(cls.name)
    if known is not None and known is not cls and \
            (known.__module__, known.__qualname__) != (cls.__module__, cls.__qualname__):
        raise ProblemError(f"a measure named {cls.name!r} is already registered "
                           f"({known.__module__}.{known.__qualname__}).")
    MEASURES[cls.name] = cls
    return cls


def measure_class(name: str) -> type[Measure]:
    """The registered measure class called ``name``.

    Raises:
        ProblemError: no such measure (with the close names).
    """
    if name not in MEASURES:
        import difflib

        close = difflib.get_close_matches(name, list(MEASURES), n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ProblemError(f"unknown measure {name!r}.{hint} Expected one of "
                           f"{', '.join(MEASURES)}.")
    return MEASURES[name]


@register_measure
@dataclass(frozen=True)
class JointDisplacement(Measure):
    """Σ w_i (q_i − q_i^N)² over the free DOFs (Abdel-Malek et al. 2006, Eq. 5), w_i = 1/Δ_i²."""

    name: ClassVar[str] = "joint_displacement"

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return joint_displacement(model, q, dofs=dofs)


@register_measure
@dataclass(frozen=True)
class Effort(Measure):
    """Σ w_i (q_i − q_i^0)² from the initial posture over the free DOFs."""

    name: ClassVar[str] = "effort"

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return effort(model, q, model.neutral if q_initial is None else q_initial, dofs=dofs)


@register_measure
@dataclass(frozen=True)
class DeltaPotentialEnergy(Measure):
    """Σ (m_k g Δh_k)² [J²] over the segments (Abdel-Malek et al. 2006, §3.1.2)."""

    name: ClassVar[str] = "delta_potential_energy"
    solver_scale: ClassVar[float] = 1e-2

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return delta_potential_energy(model, q)


@register_measure
@dataclass(frozen=True)
class Discomfort(Measure):
    """Marler's discomfort over the free DOFs (Abdel-Malek & Arora 2013, Eqs. 3.13–3.16)."""

    name: ClassVar[str] = "discomfort"
    solver_scale: ClassVar[float] = DISCOMFORT_G

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return discomfort(model, q, dofs=dofs)


#: Where the vision measure looks when nothing else is given [m] (ahead, at eye height).
DEFAULT_LOOK_AT = (1.0, 0.0, 1.6)


@register_measure
@dataclass(frozen=True)
class Vision(Measure):
    """Vision: acuity of the looked-at point, neck-limit penalty, head tilt
    (Abdel-Malek et al. 2006, Eq. 6)."""

    name: ClassVar[str] = "vision"

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return vision(model, q, np.array(DEFAULT_LOOK_AT) if look_at is None else look_at)


#: The measures every posture result reports (``result.measures``), in this order.
REPORTED_MEASURES: tuple[str, ...] = ("discomfort", "joint_displacement", "effort",
                                      "delta_potential_energy", "vision")


def reported_measures(model: Model, q: Any, *, dofs: Any = None, q_initial: Any = None,
                      look_at: Any = None) -> dict[str, Any]:
    """The :data:`REPORTED_MEASURES` at a posture, ``{name: value}`` (numbers for a numeric
    ``q`` (..., n_dof), CasADi for a symbolic one).

    Args:
        dofs: DOF indices discomfort, displacement and effort are taken over (default all).
        q_initial: The effort's reference posture (default neutral).
        look_at: The point looked at [m] (default :data:`DEFAULT_LOOK_AT`).
    """
    return {name: MEASURES[name]().value(model, q, dofs=dofs, q_initial=q_initial,
                                         look_at=look_at)
            for name in REPORTED_MEASURES}

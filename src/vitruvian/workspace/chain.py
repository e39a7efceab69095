"""Kinematic chains for workspace analysis: which DOFs move, which point reaches, from which
base posture (standing or seated).

A :class:`Chain` is the minimal interface the envelope algorithms need — joint limits, a
batched forward map and its Jacobian — so they run unchanged on the 105-DOF human (through
:func:`chain_from_spec`) and on textbook arms such as :class:`PlanarArm` (tests, closed forms).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import Any, Protocol, Sequence

import numpy as np

from vitruvian.errors import InputError, UnknownNameError
from vitruvian.kinematics import position, position_jacobian
from vitruvian.model import Model

#: Base postures: joint values [rad or m] applied on top of the neutral posture.
POSTURES: dict[str, dict[str, float]] = {
    "standing": {},
    # 0.45 m seat, hips and knees at 90 degrees (examples/tasks/seated.json, arm part dropped).
    "seated": {"pelvis_tz": -0.385, "right_hip_flexion": 1.5708, "left_hip_flexion": 1.5708,
               "right_knee_flexion": 1.5708, "left_knee_flexion": 1.5708},
}

_TIPS = {"right_arm": "right_index_tip", "left_arm": "left_index_tip"}
_BATCH = 1000     # numpy FK batch size (measured fastest, ~4 µs per posture)


class ChainLike(Protocol):
    """What the envelope algorithms need from a chain."""

    name: str
    lower: np.ndarray      # (n,) [rad]
    upper: np.ndarray      # (n,) [rad]
    dim: int               # 2 (planar) or 3

    def fk(self, x: np.ndarray) -> np.ndarray: ...            # (N, n) -> (N, dim) [m]

    def jacobian(self, x: np.ndarray) -> np.ndarray: ...      # (n,) -> (dim, n) [m/rad]


@dataclass(frozen=True)
class PlanarArm:
    """A planar revolute arm (link lengths [m], limits [rad]) — the closed-form test case of
    reference workspace.md §5.

    Attributes:
        lengths: Link lengths L_i [m].
        lower: Lower joint limits [rad].
        upper: Upper joint limits [rad].
    """

    lengths: tuple[float, ...]
    lower_limits: tuple[float, ...]
    upper_limits: tuple[float, ...]
    name: str = "planar_arm"
    dim: int = 2

    @property
    def lower(self) -> np.ndarray:
        return np.asarray(self.lower_limits, float)

    @property
    def upper(self) -> np.ndarray:
        return np.asarray(self.upper_limits, float)

    def fk(self, x: np.ndarray) -> np.ndarray:
        """Tip positions (N, 2) [m] for joint values (N, n) [rad]."""
        x = np.atleast_2d(x)
        angles = np.cumsum(x, axis=1)
        L = np.asarray(self.lengths)
        return np.stack([(L * np.cos(angles)).sum(1), (L * np.sin(angles)).sum(1)], axis=1)

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂tip/∂q (2, n) [m/rad]."""
        angles = np.cumsum(np.asarray(x, float))
        L = np.asarray(self.lengths)
        sx, cx = L * np.sin(angles), L * np.cos(angles)
        return np.stack([-np.cumsum(sx[::-1])[::-1], np.cumsum(cx[::-1])[::-1]])

    def token(self) -> str:
        return hashlib.sha1(repr(self).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Chain:
    """A chain of the human model: free DOF groups moving ``point`` from a base posture.

    Attributes:
        model: The human model.
        groups: DOF groups that move, e.g. ``("spine", "right_arm")``.
        point: The landmark that reaches (default the index fingertip of the chain's arm).
        posture: Base posture name (``standing`` or ``seated``) — the non-free DOFs' values.
        base: The full base posture (n_dof,) [rad or m].
    """

    model: Model
    groups: tuple[str, ...]
    point: str
    posture: str
    base: np.ndarray = field(repr=False)
    dim: int = 3

    def __post_init__(self) -> None:
        base = np.array(self.base, dtype=float)
        base.setflags(write=False)
        object.__setattr__(self, "base", base)

    @property
    def name(self) -> str:
        return ",".join(self.groups)

    @property
    def indices(self) -> np.ndarray:
        return self.model.group_indices(list(self.groups))

    @property
    def lower(self) -> np.ndarray:
        return self.model.lower[self.indices]

    @property
    def upper(self) -> np.ndarray:
        return self.model.upper[self.indices]

    @property
    def n(self) -> int:
        return len(self.indices)

    @property
    def side(self) -> str:
        return "left" if "left_arm" in self.groups else "right"

    def synergies(self) -> list[list[int]]:
        """Chain positions of joints that move together in the sampling: the spine levels'
        flexion, lateral bending and axial rotation."""
        names = [self.model.dof_names[i] for i in self.indices]
        spine = set(self.model.groups["spine"]) if "spine" in self.groups else set()
        out = []
        for motion in ("flexion", "lateral_bending", "axial_rotation"):
            group = [k for k, nm in enumerate(names) if nm in spine and nm.endswith(motion)]
            if len(group) > 1:
                out.append(group)
        return out

    def full_q(self, x: np.ndarray) -> np.ndarray:
        """Whole postures (N, n_dof) for free values (N, n)."""
        x = np.atleast_2d(x)
        q = np.tile(self.base, (len(x), 1))
        q[:, self.indices] = x
        return q

    def fk(self, x: np.ndarray) -> np.ndarray:
        """Positions (N, 3) [m] of ``point`` for free-DOF values (N, n) [rad]."""
        x = np.atleast_2d(x)
        out = np.empty((len(x), 3))
        for k in range(0, len(x), _BATCH):
            out[k:k + _BATCH] = position(self.model, self.full_q(x[k:k + _BATCH]), self.point)
        return out

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂x/∂q over the free DOFs (3, n) [m/rad]."""
        J = position_jacobian(self.model, self.full_q(x)[0], self.point)
        return np.asarray(J)[:, self.indices]

    def anchor(self) -> np.ndarray:
        """The chain's shoulder position at the base posture [m] (ray centre)."""
        return np.asarray(position(self.model, self.base, f"{self.side}_shoulder"), float)

    def __reduce__(self):
        # Model holds mapping proxies (not picklable): rebuild it from its anthropometry,
        # which determines it (Dask workers receive chains this way).
        return (_rebuild_chain, (body_kwargs(self.model), self.groups, self.point,
                                 self.posture, np.array(self.base)))

    def token(self) -> str:
        """A hash of everything the envelope depends on (for caches)."""
        h = hashlib.sha1()
        h.update(repr((self.groups, self.point, self.posture,
                       sorted(body_kwargs(self.model).items()))).encode())
        h.update(np.ascontiguousarray(self.base).tobytes())
        h.update(np.ascontiguousarray(self.model.lower).tobytes())
        h.update(np.ascontiguousarray(self.model.upper).tobytes())
        return h.hexdigest()[:16]


def body_kwargs(model: Model) -> dict[str, Any]:
    """Keyword arguments of :meth:`Model.from_anthropometry` that rebuild ``model``."""
    a = model.anthropometry
    return {"sex": a.sex, "stature": a.stature, "body_mass": a.body_mass,
            "hand_length": a.hand_length, "hand_breadth": a.hand_breadth, "age": a.age}


def model_from_kwargs(kwargs: dict[str, Any]) -> Model:
    """A model from :func:`body_kwargs` output (cached per process)."""
    key = tuple(sorted(kwargs.items()))
    if key not in _MODELS:
        _MODELS[key] = Model.from_anthropometry(**kwargs)
    return _MODELS[key]


_MODELS: dict[tuple, Model] = {}


def _rebuild_chain(kwargs, groups, point, posture, base) -> "Chain":
    return Chain(model_from_kwargs(kwargs), tuple(groups), point, posture, base)


def parse_chain(spec: str | Sequence[str], model: Model) -> tuple[str, ...]:
    """Group names from ``"spine,right_arm"`` (or a sequence), validated against the model.

    Raises:
        UnknownNameError: a group the model does not have.
        InputError: no arm in the chain, or both arms.
    """
    names = [s.strip() for s in (spec.split(",") if isinstance(spec, str) else spec)
             if s.strip()]
    if not names:
        raise InputError(f"chain {spec!r} is empty; give DOF groups such as 'spine,right_arm'.")
    for name in names:
        if name not in model.group_names:
            raise UnknownNameError("group", name, model.group_names, where="chain")
    arms = [n for n in names if n in _TIPS]
    if len(arms) != 1:
        raise InputError(f"chain {spec!r} must contain exactly one of right_arm, left_arm "
                         f"(got {arms or 'none'}); e.g. 'spine,right_arm' or 'right_arm'.")
    order = {g: i for i, g in enumerate(model.group_names)}
    return tuple(sorted(dict.fromkeys(names), key=order.__getitem__))


def chain_from_spec(model: Model, spec: str | Sequence[str] = "spine,right_arm", *,
                    posture: str = "standing", point: str | None = None,
                    base: Any = None) -> Chain:
    """A :class:`Chain` of ``model``.

    Args:
        model: The human model.
        spec: DOF groups, ``"spine,right_arm"`` (the 21-DOF chain) or ``"right_arm"``.
        posture: ``standing`` or ``seated`` base posture.
        point: Reaching landmark; default the chain arm's index fingertip.
        base: An explicit base posture (n_dof,) [rad or m], overriding ``posture``.

    Raises:
        InputError: unknown posture or bad chain.
    """
    groups = parse_chain(spec, model)
    if base is None:
        if posture not in POSTURES:
            raise InputError(f"posture {posture!r} is not known; expected one of "
                             f"{', '.join(POSTURES)}.")
        base = model.state_from_joints(POSTURES[posture], where="posture").q
    else:
        base = np.asarray(base, float)
    arm = next(g for g in groups if g in _TIPS)
    point = point or _TIPS[arm]
    if not model.has_landmark(point):
        raise UnknownNameError("landmark", point, model.landmark_names, where="chain point")
    return Chain(model, groups, point, posture, base)


def fibonacci_directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly on the sphere, neighbours consecutive (spiral)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = k * math.pi * (3 - math.sqrt(5))
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)

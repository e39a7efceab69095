"""Shared fixtures: a seeded rng and three models (planar 2R arm, textbook 3-DOF arm, full body)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vitruvian as vt
from vitruvian.anthropometry import Anthropometry
from vitruvian.model import Dof, Landmark, Model, Segment

PLANAR_LINKS = (0.4, 0.3)          # [m]
ARM3_LINKS = (0.5, 0.35, 0.25)     # d1, a2, a3 [m]


def _dof(name, parent, theta_offset=0.0, d=0.0, a=0.0, alpha=0.0, lower=-math.pi,
         upper=math.pi):
    return Dof(name=name, group="arm", joint=name, kind="revolute", parent=parent,
               T_parent_base=np.eye(4), theta_offset=theta_offset, d=d, a=a, alpha=alpha,
               lower=lower, upper=upper, neutral=0.0)


def _segment(name, dof, mass=1.0):
    return Segment(name=name, parent_dof=dof, T_dof_segment=np.eye(4), parent_segment=None,
                   mass=mass, com=np.zeros(3), inertia=np.eye(3) * 0.01, length=0.1, radius=0.02,
                   tip=np.zeros(3))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20061)


@pytest.fixture(scope="session")
def planar_arm() -> Model:
    """Planar 2R arm in standard DH: alpha = d = 0, a1 = L1, a2 = L2 (closed-form FK)."""
    L1, L2 = PLANAR_LINKS
    dofs = (_dof("shoulder", -1, a=L1), _dof("elbow", 0, a=L2))
    segments = (_segment("upper", 0), _segment("hand", 1))
    return Model(anthropometry=Anthropometry(), dofs=dofs, segments=segments,
                 landmarks=(Landmark("tip", "hand", np.zeros(3)),), groups={"arm": ("shoulder",
                                                                                    "elbow")})


@pytest.fixture(scope="session")
def arm3() -> Model:
    """The textbook anthropomorphic (elbow) arm, Spong et al. Table 3.x: base rotation
    (d1, alpha1 = 90°), then two parallel revolutes with a2, a3."""
    d1, a2, a3 = ARM3_LINKS
    dofs = (_dof("waist", -1, d=d1, alpha=math.pi / 2), _dof("shoulder", 0, a=a2),
            _dof("elbow", 1, a=a3))
    segments = (_segment("base", 0), _segment("upper", 1), _segment("hand", 2))
    return Model(anthropometry=Anthropometry(), dofs=dofs, segments=segments,
                 landmarks=(Landmark("tip", "hand", np.zeros(3)),),
                 groups={"arm": ("waist", "shoulder", "elbow")})


@pytest.fixture(scope="session")
def full_body() -> Model:
    return vt.Model.from_anthropometry()


def random_postures(model: Model, rng: np.random.Generator, count: int) -> np.ndarray:
    """Uniform postures within the joint limits (pelvis translations within ±0.5 m)."""
    lower = np.maximum(model.lower, -0.5)
    upper = np.minimum(model.upper, 0.5)
    prismatic = np.array([d.kind == "prismatic" for d in model.dofs])
    lo = np.where(prismatic, lower, model.lower)
    hi = np.where(prismatic, upper, model.upper)
    return rng.uniform(lo, hi, size=(count, model.n_dof))

"""Skins built once per session (5th-percentile female, 50th and 95th male) and helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vitruvian as vt

pytest.importorskip("skimage", reason="the skin extra (scikit-image) is not installed")
pytest.importorskip("fast_simplification", reason="the skin extra is not installed")

BODIES = {"female_5": ("female", 5), "male_50": ("male", 50), "male_95": ("male", 95)}


@pytest.fixture(scope="session")
def bodies():
    """{name: (model, skin)} for the three reference bodies, generated (not cached)."""
    from vitruvian.skin import build_skin

    out = {}
    for name, (sex, percentile) in BODIES.items():
        model = vt.Model.from_anthropometry(sex=sex, percentile=percentile)
        out[name] = (model, build_skin(model))
    return out


@pytest.fixture(scope="session")
def male50(bodies):
    return bodies["male_50"]


@pytest.fixture(scope="session")
def skin_cache(tmp_path_factory, male50):
    """A skin cache folder holding the 50th-percentile male, for the CLI tests."""
    from vitruvian.skin.skin import DEFAULT_TARGET_FACES, _cache_key

    model, skin = male50
    folder = tmp_path_factory.mktemp("skin-cache")
    key = _cache_key(model, model.anthropometry.stature / 450.0, DEFAULT_TARGET_FACES)
    skin.to_npz(folder / f"skin-{key}.npz")
    return folder


def posture(model, skin, **joints_deg):
    """The bind posture with some joints set [deg]."""
    q = skin.q_bind.copy()
    for name, value in joints_deg.items():
        q[model.dof_index(name)] = math.radians(value)
    return q


def fist_joints() -> dict[str, float]:
    """A closed fist on both hands [deg]."""
    out = {}
    for side in ("right", "left"):
        for finger in ("index", "middle", "ring", "little"):
            out |= {f"{side}_{finger}_mcp_flexion": 90, f"{side}_{finger}_pip_flexion": 100,
                    f"{side}_{finger}_dip_flexion": 70}
        out |= {f"{side}_thumb_cmc_flexion": 30, f"{side}_thumb_cmc_abduction": 40,
                f"{side}_thumb_mcp_flexion": 45, f"{side}_thumb_ip_flexion": 60}
    return out


EXTREMES = {
    "elbow 145°": {"right_elbow_flexion": 145, "left_elbow_flexion": 145},
    "knee 140°": {"right_knee_flexion": 140, "left_knee_flexion": 140},
    "shoulder flexion 170°": {"right_shoulder_flexion": 170, "left_shoulder_flexion": 170},
    "forearm twist +80°": {"right_forearm_pronation": 80, "left_forearm_pronation": 80},
    "forearm twist -80°": {"right_forearm_pronation": -80, "left_forearm_pronation": -80},
    "fist": fist_joints(),
}


def rng() -> np.random.Generator:
    return np.random.default_rng(20061)

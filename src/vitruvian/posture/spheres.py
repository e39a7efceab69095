"""Collision spheres fitted to the body segments (seed Eq. 7; reference §11).

DEFAULT radii from the anthropometry (reference §11: half the segment breadth/depth, plus 5 mm
clearance): trunk two lateral columns of radius 0.055 H (chest depth ≈ 0.22 m, breadth ≈ 0.2 H
over both columns), head 0.055 H, upper arm 0.025 H, forearm 0.02 H, hand 0.4 HB at the palm,
thigh 0.04 H, shank 0.028 H (H = stature, HB = hand breadth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vitruvian.model import Model

CLEARANCE = 0.005  # [m], reference §11 DEFAULT


@dataclass(frozen=True)
class BodySphere:
    """A sphere fixed on a segment: centre ``offset`` in the segment frame [m], ``radius`` [m]
    (clearance included); ``region`` groups spheres for pair selection."""

    segment: str
    offset: tuple[float, float, float]
    radius: float
    region: str


def _along(model: Model, segment: str, fractions, radius: float, region: str,
           lateral: float = 0.0) -> list[BodySphere]:
    seg = model.segment(segment)
    out = []
    for f in fractions:
        c = seg.tip * f + np.array([0.0, lateral, 0.0])
        out.append(BodySphere(segment, tuple(float(v) for v in c), radius + CLEARANCE, region))
    return out


def body_spheres(model: Model) -> list[BodySphere]:
    """The default collision spheres of the full-body model."""
    H = model.anthropometry.stature
    HB = model.anthropometry.hand_breadth
    spheres: list[BodySphere] = []
    for part in ("lower_trunk", "middle_trunk", "upper_trunk"):
        for lateral in (-0.045 * H, 0.045 * H):
            spheres += _along(model, part, (0.5,), 0.055 * H, "trunk", lateral)
    spheres += _along(model, "upper_thorax", (0.0,), 0.05 * H, "trunk")
    head = model.segment("head")
    spheres.append(BodySphere("head", tuple(float(v) for v in head.com), 0.055 * H + CLEARANCE,
                              "head"))
    spheres += _along(model, "pelvis", (0.0,), 0.06 * H, "pelvis")
    for side in ("right", "left"):
        spheres += _along(model, f"{side}_upper_arm", (0.3, 0.65, 0.95), 0.025 * H,
                          f"{side}_upper_arm")
        spheres += _along(model, f"{side}_forearm", (0.15, 0.5, 0.85), 0.02 * H,
                          f"{side}_forearm")
        palm = model.landmark(f"{side}_palm").position
        spheres.append(BodySphere(f"{side}_hand", tuple(float(v) for v in palm),
                                  0.4 * HB + CLEARANCE, f"{side}_hand"))
        spheres += _along(model, f"{side}_thigh", (0.35, 0.75), 0.04 * H, f"{side}_thigh")
        spheres += _along(model, f"{side}_shank", (0.3, 0.7), 0.028 * H, f"{side}_shank")
    return spheres


# Region pairs a real body can bring together (hands and forearms against the trunk, head,
# thighs and the other arm; the upper arm against the head). Others are skipped.
_PAIRS = []
for _side, _other in (("right", "left"), ("left", "right")):
    for _limb in (f"{_side}_hand", f"{_side}_forearm"):
        _PAIRS += [(_limb, "trunk"), (_limb, "head"), (_limb, "pelvis"), (_limb, "right_thigh"),
                   (_limb, "left_thigh"), (_limb, f"{_other}_forearm"),
                   (_limb, f"{_other}_upper_arm")]
    _PAIRS += [(f"{_side}_upper_arm", "head")]
_PAIRS += [("right_hand", "left_hand")]
_PAIRS += [("right_shank", "left_shank"), ("right_thigh", "left_thigh")]


def collision_pairs(model: Model, spheres: list[BodySphere]) -> list[tuple[int, int]]:
    """Index pairs of spheres to keep apart: regions in the allowed list, never the same
    segment, and not already touching in the neutral posture (anatomical neighbours)."""
    from vitruvian.kinematics import Kinematics

    kin = Kinematics(model, model.neutral)
    centres = [kin.position(s.segment, s.offset) for s in spheres]
    allowed = {frozenset(p) for p in _PAIRS}
    pairs = []
    for i in range(len(spheres)):
        for j in range(i + 1, len(spheres)):
            a, b = spheres[i], spheres[j]
            if a.segment == b.segment or frozenset((a.region, b.region)) not in allowed:
                continue
            if np.linalg.norm(centres[i] - centres[j]) < a.radius + b.radius:
                continue
            pairs.append((i, j))
    return pairs

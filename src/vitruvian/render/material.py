"""Looks: the skin-tone material and its procedural texture (solid value noise, no UVs needed).

The texture is evaluated at the *rest* (bind) position of each surface point, so it sticks to
the skin when the body moves. For file formats that need an image, :func:`texture_image` bakes
a tileable 2-D version of the same noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    """A simple physically-inspired material (colours are sRGB in 0–1).

    Attributes:
        base_color: Albedo (sRGB, 0–1).
        roughness: Microfacet roughness 0–1 (glTF metallic-roughness model).
        specular: Blinn–Phong specular strength for the built-in renderer.
        texture_strength: Relative albedo variation of the procedural texture (0 = none).
    """

    base_color: tuple[float, float, float] = (0.87, 0.72, 0.62)   # DEFAULT light skin tone
    roughness: float = 0.6
    specular: float = 0.12
    texture_strength: float = 0.06


SKIN = Material()
CLAY = Material(base_color=(0.80, 0.74, 0.68), specular=0.08, texture_strength=0.0)


def _hash(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    h = (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    h = h ^ (h >> 16)
    return (h & 0xFFFF).astype(np.float64) / 65535.0


def value_noise(points: np.ndarray, frequency: float) -> np.ndarray:
    """Smooth 3-D value noise in [0, 1] at ``points`` (n, 3) [m], ``frequency`` [1/m]."""
    p = np.asarray(points, float) * frequency
    i = np.floor(p).astype(np.int64)
    f = p - i
    f = f * f * (3 - 2 * f)
    out = np.zeros(len(p))
    for dx in (0, 1):
        wx = f[:, 0] if dx else 1 - f[:, 0]
        for dy in (0, 1):
            wy = f[:, 1] if dy else 1 - f[:, 1]
            for dz in (0, 1):
                wz = f[:, 2] if dz else 1 - f[:, 2]
                out += wx * wy * wz * _hash(i[:, 0] + dx, i[:, 1] + dy, i[:, 2] + dz)
    return out


def skin_texture(rest_points: np.ndarray, material: Material = SKIN) -> np.ndarray:
    """Albedo (n, 3) sRGB of the procedural skin at rest positions (n, 3) [m].

    Three octaves of value noise (pores ≈ 4 mm, blotches ≈ 2 cm and ≈ 8 cm) modulate the
    brightness and, slightly, the redness of ``material.base_color``.
    """
    base = np.asarray(material.base_color)
    if material.texture_strength <= 0:
        return np.broadcast_to(base, (len(rest_points), 3)).copy()
    n = (0.5 * value_noise(rest_points, 250.0) + 0.3 * value_noise(rest_points, 50.0)
         + 0.2 * value_noise(rest_points, 12.0)) - 0.5
    red = value_noise(rest_points + 3.7, 30.0) - 0.5
    s = material.texture_strength
    colour = base[None, :] * (1.0 + 2.0 * s * n[:, None])
    colour += s * red[:, None] * np.array([0.35, -0.10, -0.15])
    return np.clip(colour, 0.0, 1.0)


def texture_image(size: int = 256, material: Material = SKIN) -> np.ndarray:
    """A tileable RGB image (size, size, 3) uint8 of the skin texture (for glTF/OBJ)."""
    # Sample the noise on a torus embedded in 4-D → 3-D projection keeps it tileable enough:
    # use a periodic lattice by wrapping the integer coordinates.
    u = (np.arange(size) + 0.5) / size
    U, V = np.meshgrid(u, u, indexing="xy")
    cells = 32
    pts = np.column_stack([U.ravel() * cells, V.ravel() * cells, np.zeros(U.size)])
    out = np.zeros(len(pts))
    for octave, weight in ((1, 0.5), (4, 0.3), (16, 0.2)):
        period = cells // octave
        p = pts / octave
        i = np.floor(p).astype(np.int64)
        f = p - i
        f = f * f * (3 - 2 * f)
        acc = np.zeros(len(p))
        for dx in (0, 1):
            wx = f[:, 0] if dx else 1 - f[:, 0]
            for dy in (0, 1):
                wy = f[:, 1] if dy else 1 - f[:, 1]
                acc += wx * wy * _hash((i[:, 0] + dx) % period, (i[:, 1] + dy) % period,
                                       i[:, 2] * 0 + octave)
        out += weight * acc
    n = out - 0.5
    base = np.asarray(material.base_color)
    s = max(material.texture_strength, 0.05)
    colour = np.clip(base[None, :] * (1.0 + 2.0 * s * n[:, None]), 0, 1)
    return (colour.reshape(size, size, 3) * 255 + 0.5).astype(np.uint8)

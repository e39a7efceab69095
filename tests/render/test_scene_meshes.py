"""vitruvian.render: primitive meshes against closed forms, obstacle scene meshes, PNG bytes."""

from __future__ import annotations

import zlib

import numpy as np

from vitruvian import render
from vitruvian.render.scene import OBSTACLE_COLOR
from vitruvian.render.shapes import box_triangles, capsule_triangles, plane_triangles


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_box_is_closed_outward_and_of_the_right_volume() -> None:
    v, f = box_triangles((0.1, -0.2, 0.3), (0.4, 0.5, 0.6))
    assert abs(_signed_volume(v, f) - 0.4 * 0.5 * 0.6) < 1e-12          # outward: positive


def test_capsule_surface_lies_at_its_radius_from_the_axis() -> None:
    a, b, r = np.array([0.0, 0.1, 0.2]), np.array([0.3, -0.2, 0.9]), 0.05
    v, f = capsule_triangles(a, b, r)
    t = np.clip((v - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    distance = np.linalg.norm(v - (a + t[:, None] * (b - a)), axis=1)
    np.testing.assert_allclose(distance, r, atol=1e-12)
    # the icosphere (r = 1) volume tends to 4/3 π from below; the capsule adds π r² L
    length = float(np.linalg.norm(b - a))
    expected = 4.0 / 3.0 * np.pi * r ** 3 + np.pi * r ** 2 * length
    assert 0.97 * expected < _signed_volume(v, f) < expected


def test_plane_patch_is_square_and_perpendicular_to_its_normal() -> None:
    point, normal = np.array([0.5, 0.0, 0.8]), np.array([1.0, 1.0, 0.0])
    v, _ = plane_triangles(point, normal, size=2.0)
    unit = normal / np.linalg.norm(normal)
    np.testing.assert_allclose((v - point) @ unit, 0.0, atol=1e-12)
    sides = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    np.testing.assert_allclose(sides, 2.0, atol=1e-12)


class _Plane:
    type = "plane"

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        return plane_triangles((0, 0, 0), (0, 0, 1), size=1.0)


class _Box:
    type = "box"

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        return box_triangles((0.0, 0.0, 0.5), (0.3, 0.3, 0.3))


def test_obstacle_meshes_draw_planes_two_sided_and_boxes_opaque() -> None:
    plane, box = render.obstacle_mesh(_Plane()), render.obstacle_mesh(_Box())
    assert len(plane.faces) == 2 * len(_Plane().triangles()[1]) and plane.opacity < 1.0
    assert len(box.faces) == 12 and box.opacity == 1.0
    assert box.color == OBSTACLE_COLOR
    picture = render.render_meshes([box], view="iso", width=64, height=48, supersample=1,
                                   floor=False)
    background = np.array([247, 247, 250])
    covered = np.abs(picture.pixels.astype(int) - background).sum(axis=2) > 40
    assert 0.02 < covered.mean() < 0.9


def test_target_sphere_has_the_given_radius() -> None:
    mesh = render.target_mesh((0.2, 0.3, 1.0), 0.02)
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - (0.2, 0.3, 1.0), axis=1), 0.02,
                               atol=1e-12)


def test_png_bytes_decode_to_the_pixels() -> None:
    """Decoded by hand (PNG spec: signature, IHDR, zlib IDAT with filter byte 0 per row)."""
    rng = np.random.default_rng(4)
    pixels = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    data = render.png_bytes(pixels)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (7, 5)
    idat = data.index(b"IDAT")
    length = int.from_bytes(data[idat - 4:idat], "big")
    raw = np.frombuffer(zlib.decompress(data[idat + 4:idat + 4 + length]), dtype=np.uint8)
    rows = raw.reshape(5, 1 + 7 * 3)
    assert np.all(rows[:, 0] == 0)
    np.testing.assert_array_equal(rows[:, 1:].reshape(5, 7, 3), pixels)


def test_write_png_replaces_the_file_whole_or_leaves_it(tmp_path, monkeypatch) -> None:
    """A picture is renamed into place: a write that fails midway keeps the old file intact
    and leaves no temporary file behind."""
    from vitruvian.render import raster

    path = tmp_path / "picture.png"
    first = np.full((2, 3, 3), 7, dtype=np.uint8)
    raster.write_png(path, first)
    assert path.read_bytes() == render.png_bytes(first)

    def interrupted(fd: int, mode: str):
        handle = open(fd, mode)  # noqa: SIM115 - closed before the error, as a crash would
        handle.write(b"\x89PNG half")
        handle.close()
        raise KeyboardInterrupt

    monkeypatch.setattr(raster.os, "fdopen", interrupted)
    try:
        raster.write_png(path, np.zeros((4, 4, 3), dtype=np.uint8))
    except KeyboardInterrupt:
        pass
    else:  # pragma: no cover - the interruption must reach the caller
        raise AssertionError("the interrupted write did not raise")
    assert path.read_bytes() == render.png_bytes(first)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["picture.png"]

"""Pictures: all styles and views render offscreen, scenes draw targets and obstacles."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import vitruvian as vt
from vitruvian.render import write_png
from vitruvian.skin import render_posture
from vitruvian.skin.scene import scene_meshes

PIL = pytest.importorskip("PIL.Image")
POSTURES = Path(__file__).resolve().parents[2] / "examples" / "postures"


@pytest.mark.parametrize("style", ["solid", "wireframe", "textured"])
@pytest.mark.parametrize("view", ["front", "side", "top", "iso"])
def test_every_view_and_style_draws_the_body(male50, tmp_path, view, style):
    model, skin = male50
    picture = render_posture(model, model.neutral, skin=skin, view=view, style=style,
                             width=160, height=120, supersample=1)
    img = np.asarray(PIL.open(picture.save(tmp_path / "p.png")).convert("RGB")).astype(int)
    assert img.shape == (120, 160, 3)
    background = np.array([247, 247, 250])
    body = np.abs(img - background).sum(axis=2) > 40
    assert 0.03 < body.mean() < 0.7


def test_full_hd_render_is_fast_enough(male50):
    model, skin = male50
    state = vt.io.read_posture(model, POSTURES / "cockpit.json")
    start = time.perf_counter()
    picture = render_posture(model, state, skin=skin, view="iso", style="solid")
    elapsed = time.perf_counter() - start
    assert picture.pixels.shape == (720, 1280, 3)
    assert elapsed < 30.0     # smoke check only: the 2 s budget is measured by make bench


def test_scene_draws_targets_and_obstacles(male50):
    model, skin = male50
    task = {"targets": [{"point": "right_index_tip", "position": [0.5, -0.3, 1.2]}],
            "obstacles": [{"type": "box", "center": [0.6, 0.0, 0.7], "size": [0.3, 0.6, 0.05]},
                          {"type": "sphere", "center": [0.5, 0.4, 1.4], "radius": 0.1},
                          {"type": "capsule", "a": [0.4, -0.6, 0.2], "b": [0.4, -0.6, 0.8],
                           "radius": 0.05},
                          {"type": "plane", "point": [0.8, 0, 0.5], "normal": [1, 0, 0]}]}
    assert len(scene_meshes(task)) == 5           # the target and the four obstacles
    picture = render_posture(model, model.neutral, skin=skin, view="front", width=320,
                             height=240, scene=task)
    img = picture.pixels.astype(int)
    red = (img[:, :, 0] > 150) & (img[:, :, 1] < 90) & (img[:, :, 2] < 90)
    blue = (img[:, :, 2] > img[:, :, 0] + 40)
    assert red.sum() > 3 and blue.sum() > 100


def test_scene_refuses_an_unknown_obstacle_kind():
    """Scenes are read by the one task-file reader: an unknown kind is an error, not skipped."""
    from vitruvian.errors import InputError

    with pytest.raises(InputError, match=r"obstacles\[0\]\.type.*'cone'"):
        scene_meshes({"obstacles": [{"type": "cone"}]})


def test_png_writer_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    pixels = rng.integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    img = np.asarray(PIL.open(write_png(tmp_path / "x.png", pixels)))
    np.testing.assert_array_equal(img, pixels)


def test_unknown_view_and_style_are_input_errors(male50):
    from vitruvian.errors import InputError

    model, skin = male50
    with pytest.raises(InputError, match="front, side, top, iso"):
        render_posture(model, model.neutral, skin=skin, view="back", width=32, height=32)
    with pytest.raises(InputError, match="solid, wireframe, textured"):
        render_posture(model, model.neutral, skin=skin, style="toon", width=32, height=32)

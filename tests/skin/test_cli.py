"""``vitruvian render`` and ``vitruvian export gltf|obj|stl`` (CliRunner, cached skin)."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from vitruvian.cli import app

runner = CliRunner()
POSTURES = Path(__file__).resolve().parents[2] / "examples" / "postures"


@pytest.fixture
def cached(skin_cache, monkeypatch):
    monkeypatch.setenv("VITRUVIAN_CACHE", str(skin_cache))


def test_render_writes_a_png_with_a_scene(cached, tmp_path):
    out = tmp_path / "cockpit.png"
    result = runner.invoke(app, ["render", str(POSTURES / "cockpit.json"), "-o", str(out),
                                 "--view", "side", "--style", "textured", "--width", "320",
                                 "--height", "200", "--scene",
                                 str(POSTURES / "cockpit_scene.yaml")])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_rejects_an_unknown_style_with_exit_2(cached, tmp_path):
    result = runner.invoke(app, ["render", str(POSTURES / "neutral.json"), "-o",
                                 str(tmp_path / "x.png"), "--style", "toon"])
    assert result.exit_code == 2
    assert "solid, wireframe, textured" in result.output


def test_export_gltf_obj_stl(cached, tmp_path):
    for fmt, name in (("gltf", "a.glb"), ("obj", "a.obj"), ("stl", "a.stl")):
        out = tmp_path / name
        result = runner.invoke(app, ["export", fmt, str(out), "--posture",
                                     str(POSTURES / "overhead_reach.json")])
        assert result.exit_code == 0, result.output
        assert out.stat().st_size > 100_000
    assert (tmp_path / "a.glb").read_bytes()[:4] == b"glTF"


def test_example_postures_are_valid_posture_files():
    import vitruvian as vt

    model = vt.Model.from_anthropometry()
    for name in ("neutral", "cockpit", "overhead_reach"):
        vt.io.read_posture(model, POSTURES / f"{name}.json")


def test_import_vitruvian_does_not_import_the_skin_dependencies():
    import subprocess
    import sys

    code = ("import sys, vitruvian; bad = {'skimage', 'trimesh', 'fast_simplification', "
            "'pygltflib'} & set(sys.modules); assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)

"""``make demo`` runs the main job and writes its outputs."""

from __future__ import annotations

import json

from vitruvian import demo


def test_demo_writes_the_model_the_urdf_and_the_cockpit_posture(tmp_path, capsys):
    demo.main(tmp_path)
    assert json.loads((tmp_path / "model.json").read_text())["dof_count"] >= 100
    assert "<robot" in (tmp_path / "vitruvian.urdf").read_text()
    result = json.loads((tmp_path / "cockpit_result.json").read_text())
    assert result["status"] == "converged"
    assert (tmp_path / "cockpit.png").read_bytes()[:4] == b"\x89PNG"
    assert "cockpit reach" in capsys.readouterr().out

"""`vitruvian assess` scores a posture result on the body the result was predicted for (its
'human' block), unless body options are given; a motion file's recorded body cannot be
overridden silently."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from vitruvian.cli import app
from vitruvian.ergonomics.assess import load_input
from vitruvian.io.posture_file import posture_to_dict
from vitruvian.model import Model, State


def _result_file(tmp_path, model: Model):
    data = posture_to_dict(model, State(model.neutral))
    data["status"] = "converged"
    body = model.anthropometry
    data["human"] = {"sex": body.sex, "stature": float(body.stature),
                     "body_mass": float(body.body_mass), "percentile": body.percentile}
    path = tmp_path / "result.json"
    path.write_text(json.dumps(data))
    return path


def test_a_posture_result_is_scored_on_its_recorded_body(tmp_path):
    small = Model.from_anthropometry(sex="female", percentile=5)
    path = _result_file(tmp_path, small)
    loaded = load_input(path)
    assert loaded.model.anthropometry.sex == "female"
    assert abs(loaded.model.anthropometry.stature - small.anthropometry.stature) < 1e-9
    assert abs(loaded.model.anthropometry.body_mass - small.anthropometry.body_mass) < 1e-9
    assert "body from the posture result's 'human'" in loaded.notes
    # body options still win: the CLI's L5/S1 load follows the body mass
    runner = CliRunner()
    own = runner.invoke(app, ["assess", str(path), "--method", "l5s1", "--json"])
    big = runner.invoke(app, ["assess", str(path), "--method", "l5s1", "--json", "--sex", "male",
                              "--percentile", "95"])
    assert own.exit_code == 0, own.output
    assert big.exit_code == 0, big.output
    assert json.loads(own.output)["model"]["stature_m"] == 1.525
    assert json.loads(big.output)["model"]["stature_m"] > 1.8

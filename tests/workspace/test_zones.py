"""Zone differentiation: grey levels, relaxed hand, mirror symmetry, Dask workers, resume,
population, CLI."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import vitruvian as vt
from vitruvian import workspace as ws
from vitruvian.errors import InputError
from vitruvian.kinematics import position

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "workspace" / "zones_coarse.yaml"
BOX = ((0.30, -0.45, 1.00), (0.50, -0.25, 1.20))


@pytest.fixture(scope="module")
def model():
    return vt.Model.from_anthropometry(sex="male", percentile=50)


def _files(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and "chunks" not in p.parts}


def test_gray_levels_follow_normalised_values(model, tmp_path):
    zv = ws.zones(ws.recipe(model), tmp_path, box=BOX, shape=4, scheduler="sync")
    r = zv.reachable
    assert r.sum() > 30
    for m in ws.MEASURES:
        f = zv.values[m][r]
        np.testing.assert_array_equal(zv.gray[m][r], np.rint(255 * (1 - f / f.max())))
    loaded = ws.load_zones(tmp_path)
    np.testing.assert_array_equal(loaded.gray["effort"], zv.gray["effort"])
    assert (tmp_path / "zones.vti").exists() and (tmp_path / "discomfort.nrrd").exists()
    assert len(list((tmp_path / "discomfort" / "xy").glob("*.png"))) == zv.grid.shape[2]
    from vitruvian.io.volume import read_nrrd
    arr, _ = read_nrrd(tmp_path / "effort.nrrd")
    np.testing.assert_array_equal(arr, zv.gray["effort"])


def test_relaxed_hand_position_is_light(model):
    tip = np.asarray(position(model, model.neutral, "right_index_tip"))
    box = (tip - 0.15, tip + 0.15)
    zv = ws.zones(ws.recipe(model), None, box=box, shape=5, scheduler="sync")
    g = zv.gray["discomfort"]
    centre = g[2, 2, 2]
    assert zv.reachable[2, 2, 2]
    assert centre >= np.percentile(g[zv.reachable], 90)


def test_left_and_right_are_mirror_images(model):
    right = ws.zones(ws.recipe(model, "spine,right_arm"), None, box=BOX, shape=4,
                     scheduler="sync")
    lo, hi = BOX
    box_left = ((lo[0], -hi[1], lo[2]), (hi[0], -lo[1], hi[2]))
    left = ws.zones(ws.recipe(model, "spine,left_arm"), None, box=box_left, shape=4,
                    scheduler="sync")
    np.testing.assert_array_equal(left.status, right.status[:, ::-1, :])
    for m in ws.MEASURES:
        np.testing.assert_allclose(np.nan_to_num(left.values[m]),
                                   np.nan_to_num(right.values[m][:, ::-1, :]), rtol=1e-4,
                                   atol=1e-8)
        assert np.abs(left.gray[m].astype(int) - right.gray[m][:, ::-1, :]).max() <= 1


def test_one_and_two_dask_workers_identical_files(model, tmp_path):
    rec = ws.recipe(model)
    ws.zones(rec, tmp_path / "w1", box=BOX, shape=4, scheduler="threads", workers=1)
    ws.zones(rec, tmp_path / "w2", box=BOX, shape=4, scheduler="threads", workers=2)
    a, b = _files(tmp_path / "w1"), _files(tmp_path / "w2")
    assert a.keys() == b.keys() and len(a) > 20
    assert all(a[k] == b[k] for k in a)


def test_killed_run_resumes_to_identical_files(tmp_path):
    args = [sys.executable, "-m", "vitruvian.cli.__main__", "zones", str(EXAMPLE),
            "--resolution", "0.15", "--scheduler", "sync", "--no-progress"]
    full = tmp_path / "full"
    subprocess.run(args + ["-o", str(full)], check=True, capture_output=True, timeout=300)
    n_chunks = len(list((full / "chunks").glob("chunk_*.npz")))
    part = tmp_path / "part"
    proc = subprocess.Popen(args + ["-o", str(part)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while time.time() < deadline:
        done = len(list((part / "chunks").glob("chunk_*.npz"))) if (part / "chunks").exists() \
            else 0
        if done >= n_chunks // 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = len(list((part / "chunks").glob("chunk_*.npz")))
    assert 0 < done < n_chunks
    assert not (part / "zones.csv").exists()
    subprocess.run(args + ["-o", str(part), "--resume"], check=True, capture_output=True,
                   timeout=300)
    a, b = _files(full), _files(part)
    assert a.keys() == b.keys() and all(a[k] == b[k] for k in a)


def test_population_accommodation(tmp_path):
    bodies = [{"sex": "female", "percentile": 5}, {"sex": "male", "percentile": 95}]
    acc = ws.accommodation(bodies, tmp_path, box=((0.3, -0.6, 0.9), (0.8, -0.1, 1.4)),
                           shape=3, scheduler="sync")
    assert set(np.unique(acc.reach)) <= {0.0, 0.5, 1.0}
    assert np.all(acc.comfort <= acc.reach)
    assert acc.reach.max() == 1.0
    assert (tmp_path / "accommodation.csv").exists() and (tmp_path / "reach_share.nrrd").exists()


def test_bad_zone_input(model, tmp_path):
    rec = ws.recipe(model)
    with pytest.raises(InputError, match="resolution"):
        ws.zones(rec, None, resolution=0.0, scheduler="sync")
    with pytest.raises(InputError, match="no volume"):
        ws.zones(rec, None, box=((0, 0, 1), (0.5, 0, 1.5)), resolution=0.1, scheduler="sync")
    with pytest.raises(InputError, match="normalise"):
        ws.zones(rec, None, resolution=0.1, normalise="median", scheduler="sync")
    with pytest.raises(InputError, match="scheduler"):
        ws.zones(rec, tmp_path, box=BOX, shape=2, scheduler="carrier-pigeon")


def test_cli_zones_example_and_errors(tmp_path):
    from typer.testing import CliRunner

    from vitruvian.cli import app

    runner = CliRunner()
    res = runner.invoke(app, ["zones", str(EXAMPLE), "--resolution", "0.2", "--scheduler",
                              "sync", "--no-progress", "-o", str(tmp_path / "z")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "z" / "zones.csv").exists()
    res = runner.invoke(app, ["zones", str(EXAMPLE), "--resolution", "-1", "-o",
                              str(tmp_path / "bad")])
    assert res.exit_code == 2 and "resolution" in res.output
    res = runner.invoke(app, ["reach", "--chain", "spine,rite_arm", "-o", str(tmp_path / "r.glb")])
    assert res.exit_code == 2 and "rite_arm" in res.output
    res = runner.invoke(app, ["reach", "--chain", "right_arm", "--samples", "20000",
                              "-o", str(tmp_path / "r.stl")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "r.stl").stat().st_size > 1000


def test_chunk_results_do_not_depend_on_history(model):
    from vitruvian.workspace.zones import solve_points

    rec = ws.recipe(model)
    a = np.array([[0.40, -0.30, 1.10], [0.45, -0.30, 1.10], [0.45, -0.25, 1.15]])
    b = np.array([[0.20, -0.50, 1.40], [0.60, -0.10, 0.90]])
    first = solve_points(rec, a)
    solve_points(rec, b)
    again = solve_points(rec, a)
    for k in first:
        np.testing.assert_array_equal(first[k], again[k])


def test_cli_population_from_csv(tmp_path):
    from typer.testing import CliRunner

    from vitruvian.cli import app

    csv = tmp_path / "people.csv"
    csv.write_text("sex,percentile,stature,body_mass\nmale,50,,\nfemale,,1.60,55\n")
    assert ws.read_bodies(csv) == [{"sex": "male", "percentile": 50.0},
                                   {"sex": "female", "stature": 1.60, "body_mass": 55.0}]
    bad = tmp_path / "bad.csv"
    bad.write_text("sex,stature\nmale,tall\n")
    with pytest.raises(InputError, match="line 2"):
        ws.read_bodies(bad)
    res = CliRunner().invoke(app, ["population", "--bodies", str(csv), "--shape", "3",
                                   "--scheduler", "sync", "--no-progress", "-o",
                                   str(tmp_path / "pop")])
    assert res.exit_code == 0, res.output
    lines = (tmp_path / "pop" / "accommodation.csv").read_text().splitlines()
    assert len(lines) == 1 + 27
    shares = {float(line.split(",")[3]) for line in lines[1:]}
    assert shares <= {0.0, 0.5, 1.0}

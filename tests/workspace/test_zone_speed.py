"""Issue 19 (zones within budget): what the cheap paths skip is checked against full solves.

* Points the reach envelope marks unreachable are never solved in a zone sweep (status 0 in
  the files): a full posture solve with the closest-posture problem (IPOPT, independent of
  the sampled envelope) confirms they are out of reach, and points well inside are reached.
* The SQP back-off (straight to IPOPT after SQP failures) gives the statuses and measures of
  the path before it (``sqp_backoff=0``) within the solver tolerance.
"""

import importlib

import numpy as np
import pytest
from scipy import ndimage

import vitruvian as vt
from vitruvian import workspace as ws
from vitruvian.errors import InputError
from vitruvian.posture.result import SolverOptions

zones_module = importlib.import_module("vitruvian.workspace.zones")


@pytest.fixture(scope="module")
def model():
    return vt.Model.from_anthropometry(sex="male", percentile=50)


@pytest.fixture(scope="module")
def rec(model):
    return ws.recipe(model)


@pytest.fixture(scope="module")
def envelope(rec):
    return ws.cached_envelope(rec.chain())


def _cells_to_boundary(envelope, points):
    """Signed distance of each point to the envelope's boundary [cells]: > 0 inside (from
    its cell to the nearest empty cell), < 0 outside (from the point to the nearest occupied
    cell centre; also off the envelope's grid)."""
    from scipy.spatial import cKDTree

    occ = envelope.occupancy
    h = envelope.grid.spacing
    centres = np.asarray(envelope.grid.origin) + h * np.argwhere(occ)
    outside = cKDTree(centres).query(points)[0] / h
    inside = ndimage.distance_transform_edt(occ)
    ijk, on_grid = envelope.grid.index(points)
    depth = -outside
    in_cell = on_grid.copy()
    in_cell[on_grid] = occ[tuple(ijk[on_grid].T)]
    depth[in_cell] = inside[tuple(ijk[in_cell].T)]
    return depth


def test_points_the_envelope_marks_unreachable_are_out_of_reach(model, rec, envelope):
    """Along rays from the shoulder, points 4 envelope cells (10 cm) beyond the sampled
    boundary (≥ 3 cells from any occupied cell) are INFEASIBLE for a full solve that ends in
    the closest-posture problem (it leaves the fingertip > 0.1 mm from the target); points 4
    cells inside (≥ 3 cells from any empty cell) are reached."""
    h = envelope.grid.spacing
    centre = np.asarray(envelope.anchor)
    directions = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.6, -0.6, 0.5],
                           [0.7, -0.3, -0.6]])
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    ts = np.arange(0.0, 2.5, h / 4)
    problem = rec.build()
    key = problem.reaches[0].key
    options = SolverOptions(tolerance=1e-6, constraint_tolerance=1e-6)    # closest=True
    checked = {"outside": 0, "inside": 0}
    for d in directions:
        ray = centre + ts[:, None] * d
        ijk, on_grid = envelope.grid.index(ray)
        occupied = np.zeros(len(ts), bool)
        occupied[on_grid] = envelope.occupancy[tuple(ijk[on_grid].T)]
        t_boundary = ts[np.flatnonzero(occupied)[-1]]          # last occupied along the ray
        points = np.array([centre + (t_boundary + s * h) * d for s in (-4, 4)])
        depth = _cells_to_boundary(envelope, points)
        for point, cells in zip(points, depth, strict=True):
            result = problem.solve(targets={key: point}, initial=problem.q_initial,
                                   options=options, allow_failure=True)
            if cells <= -3:          # what zones skip (status 0): confirmed out of reach
                assert not envelope.contains(point)[0]
                assert result.status.value == "infeasible", (point, cells, result.message)
                assert result.target_errors[key] > 1e-4
                checked["outside"] += 1
            elif cells >= 3:         # well inside: the full solve reaches it
                assert result.status.ok, (point, cells, result.message)
                assert result.target_errors[key] < 1e-5
                checked["inside"] += 1
    assert checked["outside"] >= 3 and checked["inside"] >= 3, checked


def test_zone_files_mark_points_outside_the_envelope_without_solving(rec, envelope,
                                                                    monkeypatch):
    """Status 0 exactly where the envelope says outside; only the other points are solved."""
    lo, hi = envelope.bounds
    box = (lo + 0.55 * (hi - lo), hi + 0.1)          # straddles the outer boundary
    problem = zones_module._problem(rec)
    solved: list[np.ndarray] = []
    original = problem.solve

    def counting(*args, **kwargs):
        solved.append(np.asarray(kwargs["targets"][problem.reaches[0].key]))
        return original(*args, **kwargs)

    monkeypatch.setattr(problem, "solve", counting)
    zv = ws.zones(rec, None, box=box, shape=3, scheduler="sync", envelope=envelope)
    inside = envelope.contains(zv.grid.points()).reshape(zv.grid.shape)
    assert 0 < inside.sum() < inside.size
    np.testing.assert_array_equal(zv.status == 0, ~inside)
    assert len(solved) == int(inside.sum())
    assert envelope.contains(np.array(solved)).all()


def test_sqp_backoff_keeps_the_results_of_the_old_path(rec, monkeypatch):
    """sqp_backoff (default) against 0 (the SQP tried at every point) on a coarse grid
    (≈ 16 cm spacing, where the warm-started SQP fails often): the same statuses, measures
    within 1e-6 relative, and the back-off did send points straight to IPOPT."""
    box = ((0.20, -0.65, 0.85), (0.55, -0.15, 1.35))
    problem = zones_module._problem(rec)
    direct: list[int] = []
    original = problem.solve

    def counting(*args, **kwargs):
        options = kwargs.get("options")
        direct.append(int(options is not None and options.solver == "ipopt"))
        return original(*args, **kwargs)

    monkeypatch.setattr(problem, "solve", counting)
    old = ws.zones(rec, None, box=box, shape=4, scheduler="sync", sqp_backoff=0)
    assert sum(direct) == 0
    new = ws.zones(rec, None, box=box, shape=4, scheduler="sync")
    assert sum(direct) >= 3
    np.testing.assert_array_equal(new.status, old.status)
    assert old.reachable.sum() > 20
    for m in ws.MEASURES:
        r = old.reachable
        np.testing.assert_allclose(new.values[m][r], old.values[m][r], rtol=1e-6, atol=1e-12)


def test_sqp_backoff_must_be_a_count(rec):
    for bad in (-1, 1.5, True):
        with pytest.raises(InputError, match="sqp_backoff must be a whole number"):
            ws.zones(rec, None, box=((0.3, -0.4, 1.0), (0.4, -0.3, 1.1)), shape=2,
                     scheduler="sync", sqp_backoff=bad)


def _capture(monkeypatch, problem) -> list:
    """Record the solver asked for and the result of each of the sweep problem's solves."""
    results: list = []
    original = problem.solve

    def recording(*args, **kwargs):
        result = original(*args, **kwargs)
        results.append((kwargs["options"].solver, result))
        return result

    monkeypatch.setattr(problem, "solve", recording)
    return results


def test_compiled_sweep_postures_are_ipopt_optima(rec, monkeypatch):
    """solver="compiled": every posture the compiled SQP returns is a local optimum that
    IPOPT, started there, keeps (discomfort within 1e-6 relative, target met to 10 µm); the
    compiled SQP did solve points, and the statuses equal the default path's here."""
    box = ((0.20, -0.65, 0.85), (0.55, -0.15, 1.35))
    problem = zones_module._problem(rec)
    results = _capture(monkeypatch, problem)
    fast = ws.zones(rec, None, box=box, shape=4, scheduler="sync", solver="compiled")
    by_sqp = [r for _, r in results if r.solver == "compiled SQP" and r.status.ok]
    assert len(by_sqp) >= 10, [r.solver for _, r in results]
    monkeypatch.undo()
    key = problem.reaches[0].key
    options = SolverOptions(solver="ipopt", tolerance=1e-9, constraint_tolerance=1e-9)
    for r in by_sqp:
        assert r.target_errors[key] < 1e-5
        check = problem.solve(targets={key: r.landmarks[rec.point]}, initial=r.state.q,
                              options=options)
        assert check.measures["discomfort"] == pytest.approx(r.measures["discomfort"],
                                                             rel=1e-6)
    default = ws.zones(rec, None, box=box, shape=4, scheduler="sync")
    np.testing.assert_array_equal(fast.status, default.status)


def test_sweep_settings_reach_the_chunks_and_the_manifest(rec, tmp_path, monkeypatch):
    """With an output directory too, sqp_backoff=0 tries the SQP at every point (it once
    fell back to the default back-off there) and solver="compiled" uses the compiled SQP;
    the manifest records a non-default solver and keeps the default path's manifest as it
    was (runs begun before still resume)."""
    import json

    box = ((0.20, -0.65, 0.85), (0.55, -0.15, 1.35))
    problem = zones_module._problem(rec)
    results = _capture(monkeypatch, problem)
    ws.zones(rec, tmp_path / "old", box=box, shape=3, scheduler="sync", sqp_backoff=0)
    assert {asked for asked, _ in results} == {"auto"}          # never straight to IPOPT
    assert {r.solver for _, r in results} == {"sqp", "ipopt"}
    manifest = json.loads((tmp_path / "old" / "manifest.json").read_text())
    assert manifest["sqp_backoff"] == 0 and "solver" not in manifest
    results.clear()
    ws.zones(rec, tmp_path / "fast", box=box, shape=3, scheduler="sync", solver="compiled")
    assert {asked for asked, _ in results} == {"compiled", "ipopt"}  # with the back-off
    assert "compiled SQP" in {r.solver for _, r in results}
    manifest = json.loads((tmp_path / "fast" / "manifest.json").read_text())
    assert manifest["solver"] == "compiled"


def test_sweep_solver_must_be_known(rec):
    with pytest.raises(InputError, match="solver 'ipopt' is not known for a sweep; expected "
                                         "auto or compiled"):
        ws.zones(rec, None, box=((0.3, -0.4, 1.0), (0.4, -0.3, 1.1)), shape=2,
                 scheduler="sync", solver="ipopt")


def test_cli_solver_option_reaches_the_sweep(tmp_path):
    """`vitruvian zones --solver compiled` runs the compiled sweep (its manifest says so);
    an unknown solver is refused by the option's name, exit 2, nothing written."""
    import json
    from pathlib import Path

    from typer.testing import CliRunner

    from vitruvian.cli import app

    example = Path(__file__).resolve().parents[2] / "examples" / "workspace" / "zones_coarse.yaml"
    runner = CliRunner()
    res = runner.invoke(app, ["zones", str(example), "--shape", "3", "--scheduler", "sync",
                              "--no-progress", "--solver", "compiled", "-o", str(tmp_path / "z")])
    assert res.exit_code == 0, res.output
    assert json.loads((tmp_path / "z" / "manifest.json").read_text())["solver"] == "compiled"
    res = runner.invoke(app, ["zones", str(example), "--shape", "3", "--solver", "fast",
                              "-o", str(tmp_path / "bad")])
    assert res.exit_code == 2 and "--solver 'fast'" in res.output
    assert not (tmp_path / "bad").exists()

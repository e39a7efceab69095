"""Zones on a Dask cluster of separate processes (``dask scheduler`` + two ``dask worker``
subprocesses on 127.0.0.1): the files equal the in-process run byte for byte."""

import socket
from pathlib import Path

import pytest

from vitruvian import workspace as ws
from vitruvian.errors import InputError

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "workspace" / "zones_coarse.yaml"


def _files(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and "chunks" not in p.parts}


def _listening(address: str) -> bool:
    host, port = address.removeprefix("tcp://").rsplit(":", 1)
    with socket.socket() as sock:
        sock.settimeout(1.0)
        return sock.connect_ex((host, int(port))) == 0


def test_zones_through_a_separate_process_cluster_equal_the_in_process_run(tmp_path):
    from typer.testing import CliRunner

    from vitruvian.cli import app

    runner = CliRunner()
    common = ["zones", str(EXAMPLE), "--shape", "4", "--no-progress"]
    res = runner.invoke(app, [*common, "--scheduler", "sync", "-o", str(tmp_path / "sync")])
    assert res.exit_code == 0, res.output
    with ws.spawn_cluster(2) as address:
        assert address.startswith("tcp://127.0.0.1:") and _listening(address)
        res = runner.invoke(app, [*common, "--scheduler", address, "-o",
                                  str(tmp_path / "cluster")])
        assert res.exit_code == 0, res.output
    assert not _listening(address)            # scheduler (and its workers) stopped
    sync, cluster = _files(tmp_path / "sync"), _files(tmp_path / "cluster")
    assert "zones.csv" in sync and "zones.npz" in sync and len(sync) > 10
    assert cluster == sync
    assert sync["zones.csv"].count(b"\n") == 4 ** 3 + 1


def test_compiled_sweep_through_a_separate_process_cluster_equals_the_in_process_run():
    """solver="compiled": the compiled SQP in worker processes gives the in-process values
    (a small grid where it converges at most points)."""
    import vitruvian as vt

    rec = ws.recipe(vt.Model.from_anthropometry(sex="male", percentile=50))
    box = ((0.20, -0.65, 0.85), (0.55, -0.15, 1.35))
    here = ws.zones(rec, None, box=box, shape=3, scheduler="sync", solver="compiled")
    with ws.spawn_cluster(2) as address:
        there = ws.zones(rec, None, box=box, shape=3, scheduler=address, solver="compiled")
    assert here.reachable.sum() > 10
    assert here.status.tobytes() == there.status.tobytes()
    for m in ws.MEASURES:
        assert here.values[m].tobytes() == there.values[m].tobytes()


def test_cluster_is_stopped_when_the_block_fails():
    with pytest.raises(ZeroDivisionError), ws.spawn_cluster(1) as address:
        assert _listening(address)
        1 / 0  # noqa: B018
    assert not _listening(address)


def test_spawn_cluster_needs_a_worker():
    with pytest.raises(InputError, match="workers must be at least 1; got 0"), \
            ws.spawn_cluster(0):
        pass

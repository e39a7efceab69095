"""Hypothesis fuzzing of the command line: generated files and command lines may only end in
exit 0, 1 or 2 (the package's typed errors), never a traceback, never a changed input and
never a partial output. Bounded: about 30 s of examples in all (each command keeps at most
``BUDGET`` seconds), a deadline per example."""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from pathlib import Path

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from .conftest import run  # noqa: E402

BUDGET = 2.5        # seconds of examples per command (12 commands: ≈ 30 s in all)

KEYS = ["human", "free", "targets", "fixed", "initial", "measures", "obstacles", "duration",
        "time_steps", "person", "phases", "muscles", "torques", "coefficients", "joints", "fps",
        "frames", "name", "muscle", "point", "position", "sex", "percentile", "stature", "mass",
        "activity", "right_elbow_flexion", "right_index_tip", "spine", "right_arm", "type",
        "radius", "center", "format", "dofs", "t", "times"]

numbers = st.one_of(st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 0.5, 1.2, 1e308, -1e308, 1e-308, 10**7]))
leaves = st.one_of(st.none(), st.booleans(), numbers, st.sampled_from(KEYS),
                   st.text(max_size=12))
values = st.recursive(leaves, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(KEYS), inner, max_size=5)),
    max_leaves=20)
documents = st.dictionaries(st.sampled_from(KEYS), values, max_size=6)


def _serialise(kind: str, document: object, raw: bytes) -> bytes:
    if kind == "raw":
        return raw
    if kind == "json":
        return json.dumps(document, allow_nan=True).encode("utf-8")
    return yaml.safe_dump(document, allow_unicode=True).encode("utf-8")


files = st.tuples(st.sampled_from(["json", "yaml", "raw"]), documents,
                  st.binary(max_size=64))

COMMANDS = {
    "posture": lambda f, o: ["posture", f, "-o", o / "r.json"],
    "landmarks": lambda f, o: ["landmarks", f, "--json"],
    "model": lambda f, o: ["model", "--model", f, "-o", o / "m.json"],
    "urdf": lambda f, o: ["export", "urdf", o / "m.urdf", "--model", f],
    "heart": lambda f, o: ["heart", f, "-o", o / "h.csv"],
    "static-opt": lambda f, o: ["muscles", "static-opt", f, "--json"],
    "forces": lambda f, o: ["muscles", "forces", f, "-o", o / "a.csv"],
    "motion": lambda f, o: ["motion", f, "-o", o / "m.json", "--time-steps", "3"],
    "same-output": lambda f, o: ["posture", f, "-o", f],
    "start-library": lambda f, o: ["start-library", f, "-o", o / "l.npz", "--samples", "2",
                                   "--no-cache"],
    "posture-batch": lambda f, o: ["posture-batch", f, "--targets", f, "-o", o / "p.csv"],
    "motion-library": lambda f, o: ["motion-library", f, "-o", o / "l.json", "--points", "1",
                                    "--time-steps", "3"],
}
_started: dict[str, float] = {}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_fuzz_command(command: str) -> None:
    @settings(max_examples=100, deadline=20_000, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(content=files, suffix=st.sampled_from([".json", ".yaml", ".csv", ""]))
    def check(content: tuple[str, object, bytes], suffix: str) -> None:
        start = _started.setdefault(command, time.monotonic())
        if time.monotonic() - start > BUDGET:
            return
        folder = Path(tempfile.mkdtemp(prefix="vt_fuzz_"))
        try:
            data = _serialise(*content)
            path = folder / f"input{suffix}"
            path.write_bytes(data)
            out = folder / "out"
            result = run(*COMMANDS[command](path, out))
            assert result.exit_code in (0, 1, 2), (command, data[:200], result.output)
            if result.exception is not None:
                assert isinstance(result.exception, SystemExit), (
                    command, data[:200], repr(result.exception))
            assert "Traceback" not in result.output
            assert path.read_bytes() == data, "the input file was changed"
            leftovers = [p.name for p in folder.rglob("*") if "partial" in p.name]
            assert not leftovers, leftovers
            for written in out.glob("*.json") if out.is_dir() else []:
                json.loads(written.read_text(encoding="utf-8"),
                           parse_constant=_fail)
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    check()


def _fail(constant: str) -> float:
    raise AssertionError(f"a written JSON holds {constant}")

"""Run ``tests/blender_probe.py`` in a Python that has Blender's ``bpy`` module.

Blender runs in a subprocess: the ``bpy`` wheel pins ``numpy<2`` (vitruvian's environment has
numpy 2), weighs ~1 GB in memory and owns process-wide state, so it lives in its own
environment, by default ``.venv/blender`` (``python3.11 -m venv .venv/blender &&
.venv/blender/bin/pip install bpy==5.0.1``). The interpreter is, in this order,
``$VITRUVIAN_BLENDER_PYTHON``, ``.venv/blender/bin/python``, or this Python if it has ``bpy``.
Tests skip when none is found.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBE = Path(__file__).resolve().with_name("blender_probe.py")
INSTALL = ("python3.11 -m venv .venv/blender && .venv/blender/bin/pip install bpy==5.0.1, or "
           "set VITRUVIAN_BLENDER_PYTHON to a Python that has bpy")


@functools.lru_cache(maxsize=1)
def blender_python() -> str | None:
    """The path of a Python interpreter that can ``import bpy``, or None."""
    candidates = [os.environ.get("VITRUVIAN_BLENDER_PYTHON", ""),
                  str(ROOT / ".venv" / "blender" / "bin" / "python")]
    for candidate in candidates:
        if candidate and Path(candidate).exists():
            check = subprocess.run([candidate, "-c", "import bpy"], capture_output=True,
                                   timeout=300, check=False)
            if check.returncode == 0:
                return candidate
    if importlib.util.find_spec("bpy") is not None:
        return sys.executable
    return None


def require_blender() -> str:
    """:func:`blender_python`, or skip the calling test."""
    import pytest

    python = blender_python()
    if python is None:
        pytest.skip(f"Blender's bpy module is not installed ({INSTALL})")
    return python


def run_probe(kind: str, path: Path, out: Path, *options: str) -> dict:
    """Import ``path`` (``kind`` "bvh" or "gltf") in Blender; the probe's JSON as a dict."""
    python = require_blender()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    proc = subprocess.run([python, str(PROBE), kind, str(path), str(out), *options],
                          capture_output=True, text=True, timeout=600, env=env, check=False)
    if proc.returncode != 0:
        raise AssertionError(f"Blender failed on {path.name} (exit {proc.returncode}):\n"
                             f"{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return json.loads(out.read_text(encoding="utf-8"))

"""``import vitruvian`` must work with only the core dependencies."""

from __future__ import annotations

import subprocess
import sys


def test_import_vitruvian_loads_no_optional_dependency():
    code = ("import sys, vitruvian, vitruvian.kinematics, vitruvian.anthropometry\n"
            "optional = {'typer', 'rich', 'matplotlib', 'pinocchio', 'viser', 'trimesh'}\n"
            "loaded = optional & set(sys.modules)\n"
            "assert not loaded, loaded\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "vitruvian.cli", "--help"], capture_output=True,
                         text=True, check=True)
    assert "posture" in out.stdout.lower() or "model" in out.stdout

"""docs/extending.md: its first example runs as written (a user task and a user measure in a
posture problem) and meets its own check (the inequality holds at the solution)."""

from __future__ import annotations

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "extending.md"


def test_the_extending_example_runs_and_its_shelf_constraint_holds(capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 2
    namespace: dict = {"__name__": "extending_example"}
    exec(compile(blocks[0], str(DOC), "exec", dont_inherit=True), namespace)  # noqa: S102
    result = namespace["result"]
    assert result.status.ok
    assert result.target_errors["left_index_tip"] < 1e-6
    assert result.landmarks["right_index_tip"][2] >= 1.30 - 1e-6
    assert "head_level" in result.costs
    exec(compile(blocks[1], str(DOC), "exec", dont_inherit=True), namespace)        # noqa: S102
    assert namespace["session"].warm is None                    # after reset()
    assert namespace["b"].solver == "sqp"
    assert "converged" in capsys.readouterr().out

"""Every --help shows bracketed units and examples literally, and documents every option."""

from __future__ import annotations

from typing import Any

import pytest
import typer

from vitruvian.cli import app

from .conftest import plain, run


def _commands() -> list[tuple[list[str], Any]]:
    root = typer.main.get_command(app)
    found: list[tuple[list[str], Any]] = []

    def walk(path: list[str], command: Any) -> None:
        found.append((path, command))
        for name, sub in getattr(command, "commands", {}).items():   # typer vendors click
            walk([*path, name], sub)

    walk([], root)
    return found


COMMANDS = _commands()


@pytest.mark.parametrize("path", [p for p, _ in COMMANDS], ids=lambda p: " ".join(p) or "root")
def test_help_keeps_brackets_and_documents_every_option(path: list[str]) -> None:
    command = dict((tuple(p), c) for p, c in COMMANDS)[tuple(path)]
    result = run(*path, "--help")
    assert result.exit_code == 0, result.output
    shown = plain(result.output)
    sources = [command.help or ""] + [getattr(p, "help", None) or "" for p in command.params]
    for text in sources:
        # every bracketed piece of the source text ("[m]", "[0.55, -0.20, 1.10]") is shown
        for start in range(len(text)):
            if text[start] == "[" and (start == 0 or text[start - 1] != "\\"):
                end = text.find("]", start)
                if end > 0 and "\n" not in text[start:end]:
                    piece = " ".join(text[start:end + 1].split())
                    assert piece in shown, (piece, path)
    for param in command.params:
        if getattr(param, "param_type_name", "") == "option" and param.name != "help":
            assert getattr(param, "help", None), f"{' '.join(path)} {param.opts} has no help"


def test_known_units_are_visible() -> None:
    assert "Voxel size [m]" in plain(run("reach", "--help").output)
    assert "free: [spine, right_arm]" in plain(run("posture", "--help").output)
    assert "Load held in the hand [kg]" in plain(run("muscles", "forces", "--help").output)
    assert "energy [kJ, cumulative" in plain(run("heart", "--help").output)
    assert "mu [Pa]" in plain(run("stress", "verify", "uniaxial", "--help").output)


def test_serve_help_says_what_host_exposes() -> None:
    shown = plain(run("serve", "--help").output)
    assert "0.0.0.0" in shown and "without authentication" in shown
    assert "1–65535" in shown


def test_error_messages_name_real_attributes_and_counts() -> None:
    import vitruvian as vt
    from vitruvian.errors import UnknownNameError

    model = vt.Model.from_anthropometry()
    problem = vt.posture.PostureProblem(model, tasks=[vt.posture.Reach("right_index_tip")],
                                        free=["right_arm"])
    with pytest.raises(UnknownNameError) as info:
        problem.solve(targets={"left_index_tip": (0.4, 0.2, 1.2)})
    assert "target_names" not in str(info.value) and "'right_index_tip'" in str(info.value)
    with pytest.raises(UnknownNameError) as info:
        vt.kinematics.position(model, model.neutral, "right_index_tp")
    message = str(info.value)
    total = len(model.landmark_names) + len(model.segment_names)
    assert f"{total} landmarks and segments" in message
    assert f"{total} landmarks;" not in message
    for attribute in ("landmark_names", "segment_names"):
        assert hasattr(model, attribute) and f"Model.{attribute}" in message
    with pytest.raises(UnknownNameError) as info:
        model.dof_index("elbw")
    assert f"{model.n_dof} DOFs; see Model.dof_names" in str(info.value)


def test_help_paragraphs_are_reflowed_once_and_examples_keep_their_lines() -> None:
    """rich keeps a docstring's line breaks, so each paragraph's wrapped lines are joined
    before rich wraps it to the terminal; indented examples and list items stay as written."""
    from vitruvian.cli import _reflow

    text = ("Predict the posture that meets\nthe targets.\n\nTask file example:\n\n"
            "  human: {sex: male}\n  free: [spine]\n\n- one item\n- another item,\n"
            "continued\n\nExample: vitruvian posture t.yaml -o\nout/r.json")
    assert _reflow(text) == ("Predict the posture that meets the targets.\n\n"
                             "Task file example:\n\n  human: {sex: male}\n  free: [spine]\n\n"
                             "- one item\n- another item, continued\n\n"
                             "Example: vitruvian posture t.yaml -o out/r.json")
    assert _reflow(None) is None
    # end to end: at 80 columns no line of a description is a two-word stub left by a
    # second wrap (the posture command's docstring is wrapped at about 90 columns)
    shown = run("posture", "--help").stdout.splitlines()
    description = shown[:shown.index(next(s for s in shown if "Arguments" in s))]
    stubs = [line for line, after in zip(description, description[1:], strict=False)
             if line.strip() and len(line.strip()) < 25 and not line.startswith("   ")
             and after.strip() and not after.startswith("   ")]
    assert not stubs, stubs

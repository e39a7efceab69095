"""``make demo``: the main job.

1. Build the 50th-percentile male, print its summary, write ``out/model.json`` and
   ``out/vitruvian.urdf``.
2. Predict the seated cockpit reach (``examples/tasks/seated_dashboard_reach.yaml``): write
   ``out/cockpit_result.json``, a rendered picture ``out/cockpit.png`` and the skinned avatar
   in that posture as glTF, ``out/cockpit.glb`` (``make demo`` then runs the Khronos
   validator on it).
"""

from __future__ import annotations

from pathlib import Path

import vitruvian as vt

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def main(out_dir: str | Path = "out") -> None:
    from rich.console import Console

    from vitruvian.cli.model_commands import _summary
    from vitruvian.posture.render import posture_picture
    from vitruvian.posture.taskfile import load_task

    console = Console()
    out = Path(out_dir)
    model = vt.Model.from_anthropometry()
    _summary(model)
    written = [vt.io.save_model(model, out / "model.json"), vt.io.write_urdf(model,
                                                                          out / "vitruvian.urdf")]

    task = load_task(EXAMPLES / "tasks" / "seated_dashboard_reach.yaml")
    result = task.problem.solve(allow_failure=True)
    written.append(vt.io.write_json(out / "cockpit_result.json", result.to_dict()))
    task_file = EXAMPLES / "tasks" / "seated_dashboard_reach.yaml"
    written.append(posture_picture(task.model, result.q, out / "cockpit.png",
                                   targets=task.targets, obstacles=task.problem.obstacles,
                                   view="side", scene=task_file,
                                   title=f"seated dashboard reach — {result.status.value}"))
    try:
        from vitruvian.io.gltf import write_glb
        from vitruvian.skin import build_skin

        written.append(write_glb(out / "cockpit.glb", task.model, build_skin(task.model),
                                 result.state))
    except ImportError as err:   # the skin extra is optional
        console.print(f"(no .glb: {err})")
    console.print(f"cockpit reach: [bold]{result.status.value}[/bold] in "
                  f"{result.wall_time * 1000:.0f} ms, fingertip error "
                  f"{result.target_errors['right_index_tip'] * 1000:.3f} mm, discomfort "
                  f"{result.measures['discomfort']:.3g}")
    console.print("wrote:\n  " + "\n  ".join(str(p) for p in written))


if __name__ == "__main__":
    main()

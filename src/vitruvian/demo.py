"""``make demo``: the main job.

1. Build the 50th-percentile male, print its summary, write ``out/model.json`` and
   ``out/vitruvian.urdf``.
2. Seat him in the example car (the shipped example ``workplaces/car_console_reach.yaml``, see
   :mod:`vitruvian.data`: the seat placed from its geometry, the interior a CAD mesh, the left
   palm on the wheel) and predict his reach to the centre-console knob: write
   ``out/cockpit_result.json``, a rendered picture ``out/cockpit.png`` and the skinned avatar in
   that posture as glTF, ``out/cockpit.glb`` (``make demo`` then runs the Khronos validator on
   it).

The task comes from the package data, so ``python -m vitruvian.demo`` works from an installed
wheel in any folder; outputs go to ``out/`` under the current folder.
"""

from __future__ import annotations

from pathlib import Path

import vitruvian as vt
from vitruvian.data import example_path

#: The demo's task: a shipped example (package data), named relative to the examples folder.
TASK = "workplaces/car_console_reach.yaml"


def main(out_dir: str | Path = "out") -> None:
    from rich.console import Console

    from vitruvian.cli.model_commands import print_model_summary
    from vitruvian.environment import MeshObstacle
    from vitruvian.io.model_file import write_json
    from vitruvian.posture.render import posture_picture
    from vitruvian.posture.taskfile import load_task

    console = Console()
    out = Path(out_dir)
    model = vt.Model.from_anthropometry()
    print_model_summary(model)
    written = [vt.io.save_model(model, out / "model.json"), vt.io.write_urdf(model,
                                                                          out / "vitruvian.urdf")]

    task_file = example_path(TASK)
    task = load_task(task_file)
    result = task.problem.solve(allow_failure=True)
    written.append(write_json(out / "cockpit_result.json", result.to_dict()))
    # the wheel is drawn, not an obstacle: the left palm holds its rim
    wheel = MeshObstacle.from_file(example_path("workplaces/car_wheel.glb"), units="m")
    written.append(posture_picture(task.model, result.q, out / "cockpit.png",
                                   targets=task.targets,
                                   obstacles=(*task.problem.obstacles, wheel), view="side",
                                   title=f"car: reach the console knob — {result.status.value}"))
    try:
        from vitruvian.io.gltf import write_glb
        from vitruvian.skin import build_skin

        written.append(write_glb(out / "cockpit.glb", task.model, build_skin(task.model),
                                 result.state))
    except ImportError as err:   # the skin extra is optional
        console.print(f"(no .glb: {err})")
    console.print(f"cockpit reach (car, console knob): [bold]{result.status.value}[/bold] in "
                  f"{result.wall_time * 1000:.0f} ms, fingertip error "
                  f"{result.target_errors['right_index_tip'] * 1000:.3f} mm, discomfort "
                  f"{result.measures['discomfort']:.3g}")
    console.print("wrote:\n  " + "\n  ".join(str(p) for p in written))


if __name__ == "__main__":
    main()

"""Demo outputs of the skin: a picture and a validated-ready ``.glb`` of a posture.

``make demo`` can call :func:`write_demo` with the posture it predicts; run alone,
``python -m vitruvian.skin.demo`` uses the example cockpit posture.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vitruvian.data import example_path
from vitruvian.model import Model


def write_demo(model: Model, state: Any, out_dir: str | Path = "out", *,
               name: str = "posture", scene: str | Path | dict | None = None,
               view: str = "iso") -> tuple[Path, Path]:
    """Render ``state`` (textured) to ``OUT/NAME.png`` and export ``OUT/NAME.glb``.

    Returns:
        (png path, glb path).
    """
    from vitruvian.io.gltf import write_glb
    from vitruvian.skin import build_skin, render_posture

    out = Path(out_dir)
    skin = build_skin(model, cache=True)
    png = render_posture(model, state, skin=skin, view=view, style="textured",
                         scene=scene).save(out / f"{name}.png")
    glb = write_glb(out / f"{name}.glb", model, skin, state)
    return png, glb


def main(out_dir: str | Path = "out") -> None:
    from vitruvian.io.posture_file import read_posture

    model = Model.from_anthropometry()
    state = read_posture(model, example_path("postures/cockpit.json"))
    png, glb = write_demo(model, state, out_dir, name="cockpit", view="side",
                          scene=example_path("postures/cockpit_scene.yaml"))
    print(f"wrote {png} and {glb}")


if __name__ == "__main__":
    main()

"""``make demo``: build the 50th-percentile male, summarise it, write its model file and URDF."""

from __future__ import annotations

from pathlib import Path

import vitruvian as vt


def main(out_dir: str | Path = "out") -> None:
    out = Path(out_dir)
    model = vt.Model.from_anthropometry()
    from vitruvian.cli.model_commands import _summary

    _summary(model)
    model_path = vt.io.save_model(model, out / "model.json")
    urdf_path = vt.io.write_urdf(model, out / "vitruvian.urdf")
    print(f"wrote {model_path} and {urdf_path}")


if __name__ == "__main__":
    main()

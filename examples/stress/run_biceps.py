"""Biceps stress: full isometric activation and passive stretch (seed §9.2.2, Fig. 28).

Solves both example cases with the NURBS isogeometric solver and writes, for each, a ``.vtu``
for ParaView, a PNG of the stress on the mid-section and a JSON summary into ``out/stress``.

Run: .venv/bin/python examples/stress/run_biceps.py [--out DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import vitruvian.tissue as vtt

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/stress"), help="output folder")
    args = parser.parse_args(argv)
    for name in ("biceps_active", "biceps_passive"):
        case = vtt.load_case(HERE / f"{name}.yaml")
        outcome = vtt.run_case(case, args.out)
        s = outcome.summary
        print(f"{name}: {s['n_dofs']} DOFs, {s['newton_iterations']} Newton iterations, "
              f"{s['wall_time_s']:.1f} s; peak von Mises tendon "
              f"{s['max_von_mises_tendon_Pa'] / 1e4:.0f} N/cm², belly "
              f"{s['max_von_mises_belly_Pa'] / 1e4:.0f} N/cm²")
        for path in outcome.files.values():
            print(f"  wrote {path}")


if __name__ == "__main__":
    main()

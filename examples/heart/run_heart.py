"""Heart rate over a rest -> 6 min at 100 W -> rest step test (seed §8).

Loads ``rest_cycle_rest.yaml`` next to this file, simulates oxygen uptake, stroke volume and
heart rate once per second, writes ``heart.csv`` and ``heart.png`` into the output directory
(default ``out/heart``) and prints the totals. The same as::

    vitruvian heart examples/heart/rest_cycle_rest.yaml -o out/heart/heart.csv --plot out/heart/heart.png

Run: ``python examples/heart/run_heart.py [OUTPUT_DIR] [--seed-heart]``; ``--seed-heart`` uses
the seed's constant venous saturation instead of the default physiological model, to compare.
"""

from __future__ import annotations

import sys
from pathlib import Path

import vitruvian.physiology as ph

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> ph.PhysiologyResult:
    """Run the example; returns the simulation result."""
    args = list(sys.argv[1:] if argv is None else argv)
    seed_heart = "--seed-heart" in args
    args = [a for a in args if a != "--seed-heart"]
    out = Path(args[0]) if args else Path("out") / "heart"
    out.mkdir(parents=True, exist_ok=True)

    profile = ph.load_profile(HERE / "rest_cycle_rest.yaml")
    model = ph.HeartModel(venous="constant") if seed_heart else ph.HeartModel()
    result = ph.simulate(profile, heart=model)
    result.to_csv(out / "heart.csv")
    try:
        ph.plot_heart_rate(result, out / "heart.png")
    except ImportError as err:  # MissingDependency: matplotlib is the optional 'plot' extra
        print(f"(no plot: {err})")
    print(result.summary().to_text())
    print(f"\nwrote {out / 'heart.csv'} and {out / 'heart.png'}")
    return result


if __name__ == "__main__":
    main()

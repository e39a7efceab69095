"""Benchmark: simulating heart rate over task profiles of growing length (vitruvian.physiology).

Times ``simulate`` (1 s steps, the seed's §8.3.3 scheme) for a 14-min step test, a 1-h mixed job
and an 8-h shift, and a noisy power series from a motion (a new curve mapping every second).
Prints a markdown table (median, p90 over repeats) and the machine.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
from _machine import machine_report, markdown_table  # benchmarks/ is on sys.path when run

import vitruvian.physiology as ph

MAN = ph.Person(sex="male", age=30, body_mass=75.0, stature=1.76)


def _job(hours: float) -> ph.TaskProfile:
    cycle = (ph.Walking(300, speed=1.3, load=10), ph.Lifting(480, rate=6, load=12),
             ph.Rest(120), ph.Cycling(300, power=120))           # 20 min
    n = max(round(hours * 3600 / 1200), 1)
    return ph.TaskProfile(MAN, cycle * n)


def _series(seconds: int) -> ph.TaskProfile:
    rng = np.random.default_rng(8)
    t = np.arange(seconds + 1, dtype=float)
    power = np.clip(40 + 25 * np.sin(t / 20) + rng.normal(0, 8, t.size), 0, None)
    return ph.TaskProfile(MAN, (ph.PowerSeries(t, power),))


def _time(profile: ph.TaskProfile, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        ph.simulate(profile)
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    cases = [
        ("step test rest/100 W/rest, 14 min", ph.load_profile(
            Path(__file__).resolve().parents[1] / "examples/heart/rest_cycle_rest.yaml"), 20),
        ("mixed job, 1 h", _job(1.0), 5),
        ("mixed job, 8-h shift", _job(8.0), 3),
        ("noisy power series, 1 h", _series(3600), 5),
    ]
    rows = []
    for name, profile, repeats in cases:
        times = _time(profile, repeats)
        seconds = profile.duration
        median = statistics.median(times)
        p90 = float(np.percentile(times, 90))
        rows.append([name, f"{seconds:.0f}", f"{1e3 * median:.1f}", f"{1e3 * p90:.1f}",
                     f"{1e6 * median / seconds:.1f}"])
    print(markdown_table(["profile", "simulated [s]", "median [ms]", "p90 [ms]",
                          "per simulated second [µs]"], rows))
    print()
    print(machine_report())


if __name__ == "__main__":
    main()

"""Machine and library versions printed under every benchmark table."""

from __future__ import annotations

import datetime
import os
import platform
import sys
import time


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(module_name: str) -> str:
    try:
        module = __import__(module_name)
    except ImportError:
        return "not installed"
    version = getattr(module, "__version__", None)
    if version is None:
        from importlib import metadata

        try:
            version = metadata.version(module_name)
        except metadata.PackageNotFoundError:
            version = "unknown"
    return str(version)


def machine_report(extra_modules: tuple[str, ...] = ()) -> str:
    """A markdown list: date, CPU, cores, OS, Python and library versions."""
    lines = [
        f"- date: {datetime.date.today().isoformat()}",
        f"- CPU: {_cpu_name()} ({os.cpu_count()} logical cores)",
        f"- OS: {platform.platform()}",
        f"- Python: {sys.version.split()[0]}",
    ]
    for name in ("numpy", "scipy", "casadi", *extra_modules):
        lines.append(f"- {name}: {_version(name)}")
    return "\n".join(lines)


def markdown_table(header: list[str], rows: list[list[object]]) -> str:
    """Render rows as a GitHub-flavoured markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        out.append("| " + " | ".join(str(cell) for cell in row) + " |")
    return "\n".join(out)


def median_time(fn, repeats: int) -> tuple[float, float]:
    """Median and 90th percentile of ``repeats`` timed calls of ``fn`` [s]."""
    import numpy as np

    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), float(np.percentile(times, 90))

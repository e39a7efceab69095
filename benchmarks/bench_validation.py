"""Validation benchmark: predicted seated reaches against a captured person (issue 16).

Runs the seated-reaching protocol (docs/validation.md) on the ten reaches of UE-ADL
participant ADL001 (female, 1.70 m, 96 kg; 5 forward, 5 across) with the default
human-like model, the Santos discomfort, joint displacement and effort, and prints the
medians per task side by side, the issue's targets, the per-trial spread of the person, the
joint-angle errors against marker IK of the captured arm on the model scaled to the static
trial (per DOF, signed medians, and their RMS), the IK's residuals per trial, the solve times
and the machine. Writes the study files and pictures to --out (default
docs/images/validation/: arms.png, trials.png, summary.md ...).

The default data is the repository's cut (tests/data/validation: the static trial's every
10th frame and the first and last 3 frames of each reach — the protocol uses only the first and
last frames); ``--data`` points at the full exports (e.g. the UE_ADLdatabase ADL001 folder).

``--calibrate`` instead measures the candidate human-like models (docs/validation.md,
"Generalisation"): for each family of parameters the fit on all ten reaches, leave-one-trial-out
and leave-one-task-out errors (about 20 minutes on a busy 2-core machine).

Run: python benchmarks/bench_validation.py [--data DIR] [--out DIR] [--calibrate]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table

from vitruvian import measures
from vitruvian.io.markers import read_markers
from vitruvian.measures import Measure
from vitruvian.measures.human_like import THORACOSCAPULAR_PROTRACTION_RHYTHM
from vitruvian.posture.objectives import DeltaPotentialEnergy, HumanLike
from vitruvian.validation import (
    METRICS,
    PostureModel,
    Subject,
    capture_joint_angles,
    capture_reaches,
    run_reaching_study,
    scale_subject,
)
from vitruvian.validation.report import TARGETS, ik_table, write_study

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("human_like", "discomfort", "joint_displacement", "effort")
SUBJECT = Subject("female", 1.70, 96.0)
TRIALS = [f"ADL001{task}{i}" for task in ("FR", "AR") for i in range(1, 6)]


def spread(captured, task: str) -> float:
    """The person's trial-to-trial spread of the elbow [cm]: median distance of each trial's
    elbow from the task's mean elbow."""
    elbows = np.array([c.arm.elbow for c in captured if c.task == task])
    return 100.0 * float(np.median(np.linalg.norm(elbows - elbows.mean(axis=0), axis=1)))


# ---------------------------------------------------------------------------- calibration
@dataclass(frozen=True)
class _HumanLikeCandidate(HumanLike):
    """HumanLike with the clavicle-protraction rhythm (a candidate, not the default)."""

    protraction_rhythm: float = 0.0

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.human_like(
            model, q, q_initial, girdle_weight=self.girdle_weight,
            initial_share=self.initial_share, elevation_rhythm=self.elevation_rhythm,
            protraction_rhythm=self.protraction_rhythm, limit_weight=self.limit_weight,
            girdle_limit_weight=self.girdle_limit_weight, dofs=dofs)


GIRDLE_WEIGHTS = (1.0, 3.0, 10.0, 30.0, 1e3)
INITIAL_SHARES = (0.0, 0.5)
LIMIT_WEIGHTS = (1e3, 1e4)
PE_WEIGHTS = (1e-12, 1e-11, 1e-10)   # against human_like's ~1e-9 at these reaches


def candidate_points() -> dict[str, tuple[dict[str, float], tuple[Measure, ...]]]:
    """Every parameter point measured: name → (parameters, objectives)."""
    points: dict[str, tuple[dict[str, float], tuple[Measure, ...]]] = {}
    for g, a, lam in itertools.product(GIRDLE_WEIGHTS, INITIAL_SHARES, LIMIT_WEIGHTS):
        for k_p in (0.0, THORACOSCAPULAR_PROTRACTION_RHYTHM):
            params = {"girdle": g, "alpha": a, "lambda": lam, "k_p": k_p, "pe": 0.0}
            points[_point_name(params)] = (params, (_HumanLikeCandidate(
                girdle_weight=g, initial_share=a, limit_weight=lam, protraction_rhythm=k_p),))
    for g, w in itertools.product(GIRDLE_WEIGHTS[:4], PE_WEIGHTS):
        params = {"girdle": g, "alpha": 0.0, "lambda": 1e3, "k_p": 0.0, "pe": w}
        points[_point_name(params)] = (params, (_HumanLikeCandidate(girdle_weight=g),
                                                DeltaPotentialEnergy(weight=w)))
    return points


def _point_name(p: dict[str, float]) -> str:
    name = f"γ_g {p['girdle']:g}, α {p['alpha']:g}, λ {p['lambda']:g}"
    if p["k_p"]:
        name += f", k_p {p['k_p']:g}"
    if p["pe"]:
        name += f", w_PE {p['pe']:g}"
    return name


#: The candidate families: label → which points belong to it.
FAMILIES: dict[str, Callable[[dict[str, float]], bool]] = {
    "default family (γ_g, α, λ)": lambda p: p["k_p"] == 0 and p["pe"] == 0,
    "smaller: α = 0 (γ_g, λ)": lambda p: p["k_p"] == 0 and p["pe"] == 0 and p["alpha"] == 0,
    "smallest: γ_g only (α = 0, λ = 10³)": lambda p: (p["k_p"] == 0 and p["pe"] == 0
                                                      and p["alpha"] == 0
                                                      and p["lambda"] == 1e3),
    "+ protraction rhythm k_p = −0.17 (γ_g, α, λ)": lambda p: p["k_p"] != 0,
    "+ potential energy (γ_g, w_PE; α = 0, λ = 10³)": lambda p: p["pe"] != 0
                                                               or (p["k_p"] == 0
                                                                   and p["alpha"] == 0
                                                                   and p["lambda"] == 1e3
                                                                   and p["girdle"] < 100),
}
_KEYS = (("elbow_error_cm", 3.0), ("included_angle_error_deg", 10.0),
         ("swivel_error_deg", 10.0))


def _medians(rows: list[dict[str, Any]], task: str) -> list[float]:
    mine = [r for r in rows if r["task"] == task]
    return [statistics.median(abs(r[k]) for r in mine) for k, _ in _KEYS]


def _criterion(rows: list[dict[str, Any]]) -> float:
    """The issue's criterion: the largest median / target over task and metric."""
    tasks = sorted({str(r["task"]) for r in rows})
    return max(m / t for task in tasks
               for m, (_, t) in zip(_medians(rows, task), _KEYS, strict=True))


def leave_out_table(results: dict[str, list[dict[str, Any]]], names: list[str]
                    ) -> list[list[object]]:
    """Fit, leave-one-trial-out and leave-one-task-out rows for the points ``names``."""
    def best(*, without_trial: str = "", only_task: str = "") -> str:
        def kept(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
            return [r for r in rows if r["trial"] != without_trial
                    and (not only_task or r["task"] == only_task)]
        return min(names, key=lambda n: (_criterion(kept(results[n])), n))

    def cells(rows: list[dict[str, Any]], tasks: tuple[str, ...]) -> list[object]:
        out: list[object] = []
        for task in ("forward", "across"):
            values = _medians(rows, task) if task in tasks else [float("nan")] * 3
            out += ["" if np.isnan(v) else f"{v:.1f}" for v in values]
        return out

    fit = best()
    rows = [[f"fit on all {len(results[fit])} ({fit})", *cells(results[fit],
                                                              ("forward", "across"))]]
    held = []
    picks = set()
    for trial in [r["trial"] for r in results[names[0]]]:
        pick = best(without_trial=trial)
        picks.add(pick)
        held += [r for r in results[pick] if r["trial"] == trial]
    rows.append([f"leave-one-trial-out ({len(picks)} distinct pick"
                 f"{'s' if len(picks) > 1 else ''})", *cells(held, ("forward", "across"))])
    for fit_task, test_task in (("forward", "across"), ("across", "forward")):
        pick = best(only_task=fit_task)
        rows.append([f"leave-one-task-out: fit {fit_task} → test {test_task} (picks {pick})",
                     *cells([r for r in results[pick] if r["task"] == test_task],
                            (test_task,))])
    return rows


def calibrate(captured, results: dict[str, list[dict[str, Any]]] | None = None) -> None:
    """Measure every candidate point on the captured reaches and print, per family, the fit
    and the leave-one-out errors (medians: elbow cm, |included angle| and |swivel| deg)."""
    points = candidate_points()
    if results is None:
        results = {}
        models = [PostureModel(name, objectives) for name, (_, objectives) in points.items()]
        for start in range(0, len(models), 8):
            study = run_reaching_study(SUBJECT, captured, models[start:start + 8])
            for e in study.errors:
                results.setdefault(e.model, []).append(e.to_dict())
    header = ["", "elbow F (cm)", "incl. F (°)", "swivel F (°)", "elbow A (cm)", "incl. A (°)",
              "swivel A (°)"]
    for family, member in FAMILIES.items():
        names = [n for n, (params, _) in points.items() if member(params) and n in results]
        print(f"### {family}: {len(names)} points\n")
        print(markdown_table(header, leave_out_table(results, names)))
        print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=ROOT / "tests" / "data" / "validation")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "validation")
    parser.add_argument("--shoulder-reference", default="centre",
                        choices=("centre", "tubercle"))
    parser.add_argument("--calibrate", action="store_true",
                        help="measure the candidate human-like models (leave-one-out tables)")
    args = parser.parse_args()
    static = read_markers(args.data / "ADL001_static.csv.gz")
    trials = {name: read_markers(args.data / f"{name}.csv.gz") for name in TRIALS}
    captured = capture_reaches(static, trials, shoulder_reference=args.shoulder_reference)
    if args.calibrate:
        calibrate(captured)
        return
    started = time.perf_counter()
    scaled = scale_subject(SUBJECT, static)
    angles = capture_joint_angles(scaled, trials, captured)
    ik_time = time.perf_counter() - started
    started = time.perf_counter()
    study = run_reaching_study(SUBJECT, captured, MODELS, captured_angles=angles)
    elapsed = time.perf_counter() - started
    args.out.mkdir(parents=True, exist_ok=True)
    write_study(study, args.out)
    summary = study.summary()

    print(f"## Seated reaching, ADL001 ({len(captured)} reaches; shoulder reference: "
          f"{args.shoulder_reference}): medians, predicted − captured\n")
    header = ["metric", "task", *MODELS, "target"]
    rows: list[list[object]] = []
    for metric, unit in METRICS.items():
        key = f"{metric}_{unit}"
        for task in ("forward", "across"):
            target = TARGETS.get(key)
            rows.append([f"{metric.replace('_', ' ')} ({unit})", task,
                         *(f"{summary[m][task][key]:.1f}" for m in MODELS),
                         "-" if target is None else f"≤ {target:g}"])
    print(markdown_table(header, rows))
    print()
    print(f"Person's trial-to-trial elbow spread (median distance from the task mean): "
          f"forward {spread(captured, 'forward'):.1f} cm, across "
          f"{spread(captured, 'across'):.1f} cm.")
    print()
    dofs = angles[0].dofs
    print("## Joint angles: predicted − captured by marker IK on the scaled model (median over "
          "the task's trials, signed, deg; RMS: median per-trial RMS over the 9 arm DOFs)\n")
    rows = []
    for task in ("forward", "across"):
        for dof in dofs:
            rows.append([dof.removeprefix("right_"), task,
                         *(f"{summary[m][task][f'{dof}_error_deg']:+.1f}" for m in MODELS)])
        rows.append(["**RMS over the arm DOFs**", task,
                     *(f"**{summary[m][task]['joint_rms_deg']:.1f}**" for m in MODELS)])
    print(markdown_table(["DOF", "task", *MODELS], rows))
    print()
    lengths = ", ".join(f"{k} {1000 * v:.1f} mm" for k, v in scaled.lengths.items())
    print(f"Marker IK of the captured end postures (scaled model: {lengths}; static RMS "
          f"{1000 * scaled.static_rms:.1f} mm; scaling and IK of {len(angles)} trials in "
          f"{ik_time:.1f} s):\n")
    print(ik_table(study))
    print()
    iterations = {m: statistics.median(study.iterations[m]) for m in MODELS}
    print(f"All {len(MODELS) * len(captured)} predictions in {elapsed:.1f} s "
          f"(median solver iterations: "
          + ", ".join(f"{m} {v:g}" for m, v in iterations.items()) + ").")
    print(f"Files: {args.out}\n")
    print(machine_report())


if __name__ == "__main__":
    main()

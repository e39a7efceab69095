"""Run a study: every manikin of the family through every task, resumably.

Each (task, manikin) pair is one job: build the manikin's model, the task's problem for that
model (the task file's ``human`` is replaced by the manikin), solve it from the task's initial
posture, and score the predicted posture. Jobs are independent and deterministic, so they run
in this process or on Dask workers (:func:`vitruvian.workspace.execution.run_tasks`) with the
same results. Each result is written atomically to ``results/<task>/<manikin>.json`` as it
arrives; ``manifest.json`` records the settings, so ``resume=True`` continues a killed run with
the remaining jobs and finishes with files byte-identical to an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vitruvian.errors import InputError, ModelError, ProblemError, UnknownNameError
from vitruvian.study.family import (
    Family,
    Manikin,
    boundary_manikins,
    measured_manikin,
    percentile_manikins,
    sample_population,
)
from vitruvian.study.schema import StudySpec, read_study

FORMAT, VERSION = "vitruvian-study", 1


# --------------------------------------------------------------------------- loading
def slug(name: str) -> str:
    """A file-name form of a task name: lower case, runs of other characters as ``_``."""
    text = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return text or "task"


@dataclass(frozen=True)
class StudyTask:
    """A study task, ready to build for any manikin.

    Attributes:
        name: As in the study file.
        kind: "posture" or "motion".
        path: The task file.
        data: The task file's fields with the study's overrides (targets) and environment
            obstacles merged in (what the problem is built from).
        slug: File-name form of ``name``.
        see: Sight lines: ``{"targets": {name: xyz}, "occluders": [mesh dicts with absolute
            files], "cone_deg", "max_obscured"}``, or None.
    """

    name: str
    kind: str
    path: Path
    data: Mapping[str, Any]
    slug: str
    see: Mapping[str, Any] | None = None

    @property
    def base(self) -> Path:
        return self.path.parent


@dataclass(frozen=True)
class Settings:
    """What every job needs besides the task and the manikin (picklable)."""

    measures: tuple[str, ...] = ("discomfort",)
    scores: tuple[str, ...] = ("rula",)
    discomfort_max: float | None = 0.05
    rula_max: int | None = 4
    reba_max: int | None = None
    max_iterations: int = 300
    solver: Literal["auto", "sqp", "ipopt"] = "auto"


@dataclass(frozen=True)
class Study:
    """A loaded study: its file, the family, the tasks and the settings."""

    spec: StudySpec
    path: Path | None
    family: Family
    tasks: tuple[StudyTask, ...]
    settings: Settings
    inputs: tuple[Path, ...] = field(default_factory=tuple)

    @property
    def jobs(self) -> list[tuple[StudyTask, Manikin]]:
        """Every (task, manikin) pair: tasks in order, manikins in family order."""
        return [(t, m) for t in self.tasks for m in self.family]


def build_family(spec: StudySpec, base: Path) -> Family:
    """The manikins the study file names (percentiles, people, sample, boundary, in order)."""
    m = spec.manikins
    manikins: list[Manikin] = []
    if m.percentiles is not None:
        manikins += percentile_manikins(m.percentiles.sexes, m.percentiles.values)
    for k, person in enumerate(m.people):
        path = Path(person) if Path(person).is_absolute() else base / person
        if not path.is_file():
            raise InputError(f"manikins.people[{k}]: model file {person!r} does not exist "
                             f"(relative to {str(base)!r}); write one with `vitruvian model "
                             f"--json -o FILE`.")
        manikins.append(measured_manikin(path))
    if m.sample is not None:
        manikins += sample_population(m.sample.n, sex=m.sample.sex,
                                      female_share=m.sample.female_share, seed=m.sample.seed)
    if m.boundary is not None:
        manikins += boundary_manikins(m.boundary.sexes, accommodation=m.boundary.accommodation,
                                      combinations=m.boundary.combinations,
                                      centre=m.boundary.centre)
    if not manikins:
        raise InputError("manikins: the family is empty; give percentiles, people, sample or "
                         "boundary (e.g. percentiles: {sexes: [female, male], values: [5, 95]}).")
    return Family(tuple(manikins))


def _load_task(k: int, entry: Any, spec: StudySpec, base: Path) -> StudyTask:
    from vitruvian.io.taskfile import read_data, validate_task

    where = f"tasks[{k}].{entry.kind}"
    path = Path(entry.file) if Path(entry.file).is_absolute() else base / entry.file
    if not path.is_file():
        raise InputError(f"{where}: task file {entry.file!r} does not exist (relative to "
                         f"{str(base)!r}).")
    data = read_data(path)
    if not isinstance(data, dict):
        raise InputError(f"{where}: task file {entry.file!r} does not hold a mapping of task "
                         f"fields.")
    data = dict(data)
    if entry.targets is not None:
        data["targets"] = [t.model_dump(exclude_none=True) for t in entry.targets]
    extra = []
    for j, o in enumerate(spec.environment.obstacles):   # files relative to the study file
        fields = o.model_dump(exclude_none=True)
        if fields.get("type") == "mesh":
            from vitruvian.tasks.mesh import mesh_from_dict

            mesh_from_dict(fields, base=base, where=f"environment.obstacles[{j}]")
            if fields.get("file") is not None and not Path(fields["file"]).is_absolute():
                fields["file"] = str((base / fields["file"]).resolve())
        extra.append(fields)
    if extra:
        data["obstacles"] = list(data.get("obstacles") or []) + extra
    validate_task(data, kind=entry.kind, where=f"{where} {entry.file!r}")
    see = None
    if entry.see is not None:
        from vitruvian.tasks.mesh import mesh_from_dict

        occluders = []
        for j, given in enumerate(entry.see.occluders):
            occluder = dict(given)
            if occluder.get("type") != "mesh" or "file" not in occluder:
                raise InputError(f"tasks[{k}].see.occluders[{j}]: expected a mesh "
                                 f"{{type: mesh, file: FILE, units: m|mm}}; got {given!r}.")
            file = Path(str(occluder["file"]))
            occluder["file"] = str(file if file.is_absolute() else (base / file).resolve())
            mesh_from_dict(occluder, where=f"tasks[{k}].see.occluders[{j}]")   # checked now
            occluders.append(occluder)
        see = {"targets": {n: list(v) for n, v in entry.see.targets.items()},
               "occluders": occluders, "cone_deg": entry.see.cone_deg,
               "max_obscured": entry.see.max_obscured}
    return StudyTask(name=entry.name, kind=entry.kind, path=path, data=data,
                     slug=slug(entry.name), see=see)


def load_study(path: str | Path | None = None, *, spec: StudySpec | None = None,
               base: str | Path | None = None) -> Study:
    """Load a study file (or a validated spec with the folder its paths are relative to).

    Every task file is read and validated here, and every manikin named, before any work.
    """
    if spec is None:
        if path is None:
            raise InputError("give a study file or a StudySpec.")
        spec = read_study(path)
    folder = Path(base) if base is not None else (Path(path).parent if path is not None
                                                  else Path.cwd())
    family = build_family(spec, folder)
    tasks = tuple(_load_task(k, entry, spec, folder) for k, entry in enumerate(spec.tasks))
    slugs = [t.slug for t in tasks]
    for t in tasks:
        if slugs.count(t.slug) > 1:
            raise InputError(f"tasks: names {[u.name for u in tasks if u.slug == t.slug]} give "
                             f"the same file name {t.slug!r}; rename one.")
    a, c = spec.assessments, spec.comfort
    settings = Settings(measures=tuple(a.measures), scores=tuple(a.scores),
                        discomfort_max=c.discomfort_max, rula_max=c.rula_max,
                        reba_max=c.reba_max, max_iterations=spec.solver.max_iterations,
                        solver=spec.solver.solver)
    inputs = tuple([Path(path)] if path is not None else []) + tuple(t.path for t in tasks) + \
        tuple(Path(m.model_file) for m in family if m.model_file is not None) + \
        tuple(Path(o["file"]) for t in tasks if t.see for o in t.see["occluders"]) + \
        tuple(dict.fromkeys(Path(o["file"]) for t in tasks for o in t.data.get("obstacles", [])
                            if isinstance(o, dict) and o.get("file") and
                            Path(str(o["file"])).is_absolute()))
    return Study(spec=spec, path=Path(path) if path is not None else None, family=family,
                 tasks=tasks, settings=settings, inputs=inputs)


# --------------------------------------------------------------------------- one job
def _problem(task: StudyTask, model: Any) -> Any:
    """The task's posture or motion problem for ``model`` (the task file's human replaced;
    seating, obstacles and meshes exactly as ``vitruvian posture``/``motion`` read them)."""
    where = f"task {task.name!r} ({task.path.name})"
    if task.kind == "posture":
        from vitruvian.posture.taskfile import parse_task

        return parse_task(dict(task.data), where=where, base=task.base, model=model).problem
    from vitruvian.motion.taskfile import parse_motion_task

    return parse_motion_task(dict(task.data), where=where, base=task.base, model=model).problem


def _measure(name: str, model: Any, q: np.ndarray, dofs: tuple[int, ...]) -> float:
    from vitruvian import measures

    if name == "discomfort":
        return float(measures.discomfort(model, q, dofs=dofs))
    if name == "joint_displacement":
        return float(measures.joint_displacement(model, q))
    return float(measures.delta_potential_energy(model, q))


def _sight_lines(task: StudyTask, problem: Any, model: Any, q: np.ndarray) -> dict[str, Any]:
    """Sight lines from the eye point at ``q`` to the task's see-targets, cast against the
    union of the task's mesh obstacles and the extra occluders."""
    import math

    from vitruvian.environment.sightlines import eye_point, sight_lines
    from vitruvian.tasks.mesh import mesh_from_dict

    assert task.see is not None
    meshes = [o for o in problem.obstacles if getattr(o, "type", "") == "mesh"]
    meshes += [mesh_from_dict(o) for o in task.see["occluders"]]
    vertices, faces, offset = [], [], 0
    for mesh in meshes:
        v, f = mesh.triangles()
        vertices.append(np.asarray(v, dtype=float))
        faces.append(np.asarray(f, dtype=np.int64) + offset)
        offset += len(v)
    union = (np.vstack(vertices), np.vstack(faces)) if meshes else \
        (np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    lines = sight_lines(eye_point(model, q), task.see["targets"], union,
                        cone_half_angle=math.radians(task.see["cone_deg"]))
    return {name: line.to_dict() for name, line in lines.items()}


def comfort_reasons(record: Mapping[str, Any], settings: Settings) -> list[str]:
    """Why a result is not comfortable (empty: comfortable). Infeasible is a reason."""
    if not record["posture_ok"]:
        return [f"infeasible ({record['status']}, max violation "
                f"{record['max_violation']:.3g})"]
    if not record["feasible"]:
        return [f"cannot see {name!r} (obscured {line['obscured_fraction']:.0%})"
                for name, line in record.get("sight_lines", {}).items() if not line["seen"]]
    reasons = []
    d = record["measures"].get("discomfort")
    if settings.discomfort_max is not None and d is not None and d > settings.discomfort_max:
        reasons.append(f"discomfort {d:.3g} > {settings.discomfort_max:g}")
    for score, limit in (("rula", settings.rula_max), ("reba", settings.reba_max)):
        value = record["scores"].get(score)
        if limit is not None and value is not None and value["score"] > limit:
            reasons.append(f"{score.upper()} {value['score']:g} > {limit}")
    return reasons


def run_job(task: StudyTask, manikin: Manikin, settings: Settings) -> dict[str, Any]:
    """Solve one task for one manikin and score it: the content of its result file.

    The posture's measures are summed over the task's free DOFs (the moving body), the
    ergonomic scores use the whole posture; an infeasible posture gets no scores (a
    non-converged posture never flows into a score) and is not comfortable. With ``see``, the
    task is feasible only when every target is seen from the posture's eye point (central line
    clear and at most ``max_obscured`` of the cone blocked).
    """
    from vitruvian.posture.result import SolverOptions

    model = manikin.model()
    problem = _problem(task, model)
    if task.kind == "posture":
        result = problem.solve(options=SolverOptions(
            compile=False, max_iterations=settings.max_iterations, solver=settings.solver),
            allow_failure=True)
        frames = np.asarray(result.state.q, dtype=float)[None, :]
        status, violation = result.status, float(result.max_violation)
        errors = {k: float(v) for k, v in result.target_errors.items()}
        objective, iterations = float(result.objective), int(result.iterations)
    else:
        result = problem.solve(allow_failure=True)
        frames = np.asarray(result.q, dtype=float)
        status, violation = result.status, float(result.max_violation)
        errors = {k: float(v) for k, v in getattr(result, "target_errors", {}).items()}
        objective, iterations = float(result.objective), int(result.iterations)
    posture_ok = bool(status.ok)
    feasible = posture_ok
    sight: dict[str, Any] | None = None
    if task.see is not None and posture_ok:
        sight = _sight_lines(task, problem, model, frames[0])
        for line in sight.values():
            line["seen"] = bool(line["visible"] and
                                line["obscured_fraction"] <= task.see["max_obscured"])
        feasible = all(line["seen"] for line in sight.values())
    free = tuple(int(i) for i in problem.free_indices)
    per_frame = {name: [_measure(name, model, q, free) for q in frames]
                 for name in settings.measures}
    worst = int(np.argmax(per_frame["discomfort"])) if "discomfort" in per_frame else 0
    record: dict[str, Any] = {
        "format": FORMAT, "version": VERSION,
        "task": task.name, "kind": task.kind, "manikin": manikin.to_dict(),
        "status": status.value, "posture_ok": posture_ok, "feasible": feasible,
        "max_violation": violation,
        "target_errors": errors, "objective": objective, "iterations": iterations,
        "measures": {name: max(values) for name, values in per_frame.items()},
        "scores": {},
    }
    if sight is not None:
        record["sight_lines"] = sight
    if posture_ok and settings.scores:
        from vitruvian.ergonomics.assess import assess

        assessment = assess(model, frames if len(frames) > 1 else frames[0],
                            methods=list(settings.scores))
        for name, series in assessment.methods.items():
            record["scores"][name] = {"score": float(series.maximum),
                                      "action_level": int(series.maximum_level)}
        if "rula" in assessment.methods and len(frames) > 1:
            worst = int(assessment.methods["rula"].worst_frame)
    reasons = comfort_reasons(record, settings)
    record["comfortable"] = not reasons
    record["reasons"] = reasons
    record["worst_frame"] = worst
    record["q"] = [float(v) for v in frames[worst]]
    return record


# --------------------------------------------------------------------------- driver
def _manifest(study: Study) -> dict[str, Any]:
    def digest(path: Path) -> str:
        return hashlib.sha256(path.read_bytes()).hexdigest()

    return {
        "format": FORMAT, "version": VERSION,
        "study": study.spec.model_dump(mode="json"),
        "settings": {k: (list(v) if isinstance(v, tuple) else v)
                     for k, v in study.settings.__dict__.items()},
        "inputs": {str(p.name if i == 0 else p): digest(p)
                   for i, p in enumerate(study.inputs)},
        "manikins": [m.to_dict() for m in study.family],
        "tasks": [{"name": t.name, "kind": t.kind, "file": t.path.name, "slug": t.slug}
                  for t in study.tasks],
    }


def result_path(out: Path, task: StudyTask, manikin: Manikin) -> Path:
    return out / "results" / task.slug / f"{manikin.name}.json"


def check_previous_run(out: str | Path, *, resume: bool, overwrite: bool) -> None:
    """Refuse to start afresh over finished results unless ``overwrite`` (never silently)."""
    results = Path(out) / "results"
    if resume or overwrite or not results.is_dir():
        return
    finished = list(results.glob("*/*.json"))
    if finished:
        raise InputError(f"{str(out)!r} holds {len(finished)} finished results of an earlier "
                         f"study; continue it with --resume or discard them with --overwrite.")


@dataclass(frozen=True)
class StudyRun:
    """The outcome of :func:`run_study`.

    Attributes:
        study: The study.
        out: The output folder.
        records: ``{(task name, manikin name): result record}``.
        summary: Per-task shares (see :func:`summarise`).
        report: The HTML report.
        solved: Jobs solved in this run (the rest were resumed from files).
    """

    study: Study
    out: Path
    records: Mapping[tuple[str, str], Mapping[str, Any]]
    summary: Mapping[str, Any]
    report: Path | None
    solved: int

    @property
    def all_feasible(self) -> bool:
        return all(r["feasible"] for r in self.records.values())


def summarise(study: Study, records: Mapping[tuple[str, str], Mapping[str, Any]]
              ) -> dict[str, Any]:
    """Per task: how many manikins can do it, and comfortably; who cannot; the worst cases."""
    tasks = []
    n = len(study.family)
    for task in study.tasks:
        rows = [records[(task.name, m.name)] for m in study.family]
        feasible = [r for r in rows if r["feasible"]]
        comfortable = [r for r in rows if r["comfortable"]]

        def badness(r: Mapping[str, Any]) -> tuple[float, float, float, float]:
            """Infeasible first (by violation), then uncomfortable, then by the scores."""
            scores = r["scores"]
            return (0.0 if r["feasible"] else 1.0, 0.0 if r["comfortable"] else 1.0,
                    r["max_violation"] if not r["posture_ok"] else
                    sum(v["score"] for v in scores.values()),
                    float(r["measures"].get("discomfort", r["objective"])))

        # stable sort: ties keep the family order
        worst = sorted(rows, key=badness, reverse=True)
        by_sex = {}
        for sex in ("female", "male"):
            members = [r for r in rows if r["manikin"]["sex"] == sex]
            if members:
                by_sex[sex] = {"manikins": len(members),
                               "feasible": sum(r["feasible"] for r in members),
                               "comfortable": sum(r["comfortable"] for r in members)}
        tasks.append({
            "task": task.name, "kind": task.kind, "file": task.path.name,
            "manikins": n, "feasible": len(feasible), "comfortable": len(comfortable),
            "feasible_share": len(feasible) / n, "comfortable_share": len(comfortable) / n,
            "by_sex": by_sex,
            "infeasible_manikins": [r["manikin"]["name"] for r in rows if not r["feasible"]],
            "uncomfortable_manikins": [r["manikin"]["name"] for r in rows
                                       if r["feasible"] and not r["comfortable"]],
            "worst": [r["manikin"]["name"] for r in worst[:3]],
        })
    s = study.settings
    return {"format": FORMAT, "version": VERSION, "study": study.spec.name,
            "manikins": n, "tasks": tasks,
            "comfort": {"discomfort_max": s.discomfort_max, "rula_max": s.rula_max,
                        "reba_max": s.reba_max}}


def _write_json(path: Path, data: Any) -> None:
    from vitruvian.io.atomic import write_text_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def _write_csv(path: Path, study: Study, records: Mapping[tuple[str, str], Any]) -> None:
    import csv
    import io

    from vitruvian.io.atomic import write_text_atomic

    s = study.settings
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["task", "manikin", "sex", "kind", "stature_m", "sitting_height_m",
                     "arm_length_m", "body_mass_kg", "status", "feasible", "comfortable",
                     "max_violation", *s.measures, *s.scores, "reasons"])
    for task in study.tasks:
        for m in study.family:
            r = records[(task.name, m.name)]
            values = m.values()
            writer.writerow([
                task.name, m.name, m.sex, m.kind, f"{values[0]:.4f}", f"{values[1]:.4f}",
                f"{values[2]:.4f}", f"{values[3]:.2f}", r["status"], int(r["feasible"]),
                int(r["comfortable"]), f"{r['max_violation']:.3g}",
                *(f"{r['measures'][k]:.6g}" for k in s.measures),
                *((f"{r['scores'][k]['score']:g}" if k in r["scores"] else "") for k in s.scores),
                "; ".join(r["reasons"])])
    write_text_atomic(path, buffer.getvalue())


def _check_before_writing(study: Study, scheduler: str | None) -> None:
    """Refuse, before any file is written, a scheduler that is not known and a task that
    cannot be built (unknown landmark, bad mesh placement, ...), naming the study task."""
    if scheduler not in (None, "sync", "local", "threads") and "://" not in str(scheduler):
        raise InputError(f"scheduler {scheduler!r} is not known; expected sync, local, threads "
                         "or a Dask address such as tcp://host:8786.")
    if not study.family or not study.tasks:
        return
    model = next(iter(study.family)).model()
    for task in study.tasks:
        try:
            _problem(task, model)
        except (InputError, ProblemError, UnknownNameError, ModelError) as err:
            text = err.args[0] if err.args else str(err)
            raise InputError(f"study task {task.name!r}: {text}") from err


def run_study(study: Study, out: str | Path, *, resume: bool = False, overwrite: bool = False,
              scheduler: str | None = "local", workers: int | None = None,
              progress: bool = False, client: Any = None, report: bool = True,
              pictures: int = 3) -> StudyRun:
    """Run every job of ``study`` and write the results, summary and report below ``out``.

    Args:
        study: From :func:`load_study`.
        out: Output folder: ``manifest.json``, ``results/<task>/<manikin>.json``,
            ``summary.json``, ``results.csv``, ``pictures/`` and ``report.html``.
        resume: Continue a killed run in ``out`` (its manifest must match).
        overwrite: Discard the results of an earlier run in ``out``.
        scheduler: ``"local"`` (Dask processes, the default), ``"threads"``, ``"sync"``/None
            (this process) or a Dask scheduler address.
        workers: Local Dask workers (default 2).
        progress: Show a rich progress bar.
        client: An existing Dask client (overrides ``scheduler``).
        report: Write ``report.html`` (and the pictures of the worst cases).
        pictures: Worst cases drawn per task.

    Raises:
        InputError: ``out`` holds another run, or results without ``resume``/``overwrite``.
    """
    from vitruvian.io.atomic import check_folder_writable, write_text_atomic
    from vitruvian.workspace.execution import run_tasks

    out = Path(out)
    check_folder_writable(out, inputs=study.inputs, what="output folder")
    _check_before_writing(study, scheduler if client is None else None)
    manifest = json.dumps(_manifest(study), indent=1, sort_keys=True) + "\n"
    man_path = out / "manifest.json"
    results_dir = out / "results"
    if resume and man_path.exists():
        if man_path.read_text() != manifest:
            raise InputError(f"cannot resume in {str(out)!r}: it holds a study with other "
                             f"settings, manikins or task files; drop --resume (with "
                             f"--overwrite) or use another folder.")
    else:
        check_previous_run(out, resume=resume, overwrite=overwrite)
        # a fresh run: nothing of an earlier study may remain (results, worst-case pictures)
        for stale in (results_dir, out / "pictures"):
            if stale.exists():
                shutil.rmtree(stale)
    results_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(man_path, manifest)
    jobs = study.jobs
    done = {i for i, (t, m) in enumerate(jobs) if result_path(out, t, m).is_file()}

    def write(i: int, record: dict[str, Any]) -> None:
        task, manikin = jobs[i]
        _write_json(result_path(out, task, manikin), record)

    run_tasks(run_job, [(t, m, study.settings) for t, m in jobs], scheduler=scheduler,
              workers=workers, progress=progress, on_result=write, label="study",
              skip=done, client=client)
    records: dict[tuple[str, str], dict[str, Any]] = {}
    for task, manikin in jobs:
        path = result_path(out, task, manikin)
        try:
            records[(task.name, manikin.name)] = json.loads(path.read_text())
        except (OSError, ValueError) as err:      # a hand-damaged result file
            raise InputError(f"result file {str(path)!r} is unreadable ({err}); run again "
                             f"with --overwrite.") from err
    summary = summarise(study, records)
    _write_json(out / "summary.json", summary)
    _write_csv(out / "results.csv", study, records)
    report_path = None
    if report:
        from vitruvian.study.report import write_report

        report_path = write_report(study, records, summary, out, pictures=pictures)
    return StudyRun(study=study, out=out, records=records, summary=summary,
                    report=report_path, solved=len(jobs) - len(done))


def shares_table(summary: Mapping[str, Any]) -> str:
    """The per-task shares as a plain-text table (what the command prints)."""
    lines = [f"{'task':<28} {'manikins':>8} {'can do':>14} {'comfortably':>14}"]
    for t in summary["tasks"]:
        n = t["manikins"]
        lines.append(f"{t['task'][:28]:<28} {n:>8} "
                     f"{t['feasible']:>4} ({t['feasible_share']:6.1%}) "
                     f"{t['comfortable']:>4} ({t['comfortable_share']:6.1%})")
    return "\n".join(lines)


__all__ = ["Settings", "Study", "StudyRun", "StudyTask", "comfort_reasons", "load_study",
           "result_path", "run_job", "run_study", "shares_table", "summarise"]

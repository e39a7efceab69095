"""Assess a posture or a motion with every ergonomic method at once.

:func:`assess` scores each frame with the chosen methods (RULA, REBA, OWAS, L5/S1 load,
strength "% capable", fatigue) and gathers, per method, the time history of the score and of
its action level, the maximum and the worst frame, and the share of time spent in each action
level — what Siemens Jack's Task Analysis Toolkit and CATIA/DELMIA Ergonomics report for an
animation. The inputs and the thresholds each method used travel with the result, so a report
can say exactly what was assumed.

>>> import vitruvian as vt
>>> from vitruvian.ergonomics.assess import assess
>>> model = vt.Model.from_anthropometry()
>>> result = assess(model, model.neutral, methods=("rula", "reba"))
>>> result.methods["rula"].maximum, result.methods["reba"].maximum
(2.0, 1.0)
>>> result.methods["rula"].time_share()        # a posture: all its time in one level
{1: 1.0, 2: 0.0, 3: 0.0, 4: 0.0}

:func:`load_input` reads what the ``vitruvian assess`` command accepts: a posture file, a
posture result, a task file (predicted first), or a motion file (predicted or captured).
"""

from __future__ import annotations

import csv
import difflib
import inspect
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, LimitError, ProblemError
from vitruvian.io.taskfile import task_kind
from vitruvian.model import Model, State

#: The methods :func:`assess` knows, in report order.
METHODS: tuple[str, ...] = ("rula", "reba", "owas", "l5s1", "strength", "fatigue")

#: NIOSH (1981) back-compression action limit and maximum permissible limit [N].
L5S1_ACTION_LIMIT = 3400.0
L5S1_PERMISSIBLE_LIMIT = 6400.0


@dataclass(frozen=True)
class LevelBand:
    """One action level (or risk band) of a method: its number, name and colour."""

    level: int
    label: str
    colour: str          # CSS colour, green → red


# Action levels as the methods' authors define them (colours: green, yellow, orange, red).
_GREEN, _YELLOW, _ORANGE, _RED, _GREY = "#3a9d4a", "#e3c21b", "#ee8a1f", "#d23a2c", "#8a8a8a"
LEVELS: dict[str, tuple[LevelBand, ...]] = {
    # McAtamney & Corlett (1993), action levels 1–4 from the grand score.
    "rula": (LevelBand(1, "1–2 acceptable", _GREEN),
             LevelBand(2, "3–4 investigate further", _YELLOW),
             LevelBand(3, "5–6 investigate and change soon", _ORANGE),
             LevelBand(4, "7 investigate and change now", _RED)),
    # Hignett & McAtamney (2000), action levels 0–4 from the REBA score.
    "reba": (LevelBand(0, "1 negligible", _GREEN),
             LevelBand(1, "2–3 low", "#9cc43a"),
             LevelBand(2, "4–7 medium", _YELLOW),
             LevelBand(3, "8–10 high", _ORANGE),
             LevelBand(4, "11–15 very high", _RED)),
    # Karhu et al. (1977) action categories.
    "owas": (LevelBand(1, "AC1 normal", _GREEN),
             LevelBand(2, "AC2 slightly harmful", _YELLOW),
             LevelBand(3, "AC3 distinctly harmful", _ORANGE),
             LevelBand(4, "AC4 extremely harmful", _RED)),
    # NIOSH (1981): below the action limit, between the limits, above the permissible limit.
    "l5s1": (LevelBand(1, "< 3400 N (below the action limit)", _GREEN),
             LevelBand(2, "3400–6400 N (above the action limit)", _YELLOW),
             LevelBand(3, "≥ 6400 N (above the permissible limit)", _RED)),
    # 3DSSPP-style strength bands against the design and upper strength limits.
    "strength": (LevelBand(1, "≥ design limit", _GREEN),
                 LevelBand(2, "between the limits", _YELLOW),
                 LevelBand(3, "< upper limit", _RED)),
    # Fatigue (three-compartment model): every demand sustainable indefinitely (≤ R/(F+R)),
    # fatigue accumulating, residual capacity below the demand (task failure).
    "fatigue": (LevelBand(1, "sustainable (demand ≤ R/(F+R))", _GREEN),
                LevelBand(2, "fatigue accumulating", _YELLOW),
                LevelBand(3, "capacity below demand (failure)", _RED)),
}

#: The score each method's time history shows, with its unit and whether high is bad.
SCORES: dict[str, tuple[str, str, bool]] = {
    "rula": ("grand score", "", True),
    "reba": ("REBA score", "", True),
    "owas": ("action category", "", True),
    "l5s1": ("L5/S1 compression", "N", True),
    "strength": ("% capable (weakest joint)", "%", False),
    "fatigue": ("residual capacity (joint closest to failure)", "% MVC", False),
}


@dataclass(frozen=True)
class MethodSeries:
    """One method's scores over the frames of a posture (one frame) or a motion.

    Attributes:
        name: The method (``"rula"``, ...).
        score: The method's headline score per frame, shape (n_frames,).
        action_level: The action level per frame, shape (n_frames,), integers.
        columns: Further per-frame values (part scores, sides, forces), each (n_frames,).
        part_scores: Per-frame body-part scores ``{part: (n_frames,)}`` (RULA, REBA, OWAS),
            the ones that colour the body in a report.
        results: The method's own result per frame (a sequence: index it for a frame's
            result object, which has ``to_dict()``).
        thresholds: Every option and threshold the method used.
        weights: The time each frame stands for [s] (1 for a single posture).
        notes: Remarks for the report (e.g. how torques were obtained).
    """

    name: str
    score: np.ndarray
    action_level: np.ndarray
    columns: Mapping[str, np.ndarray]
    part_scores: Mapping[str, np.ndarray]
    results: Sequence[Any]
    thresholds: Mapping[str, Any]
    weights: np.ndarray
    notes: tuple[str, ...] = ()

    @property
    def levels(self) -> tuple[LevelBand, ...]:
        return LEVELS[self.name]

    @property
    def worst_frame(self) -> int:
        """Index of the worst frame (highest action level, then worst score, then earliest)."""
        high_is_bad = SCORES[self.name][2]
        key = self.score if high_is_bad else -self.score
        order = np.lexsort((-np.arange(len(key)), key, self.action_level))
        return int(order[-1])

    @property
    def maximum(self) -> float:
        """The worst score over the frames (the minimum for % capable and capacity)."""
        return float(self.score[self.worst_frame])

    @property
    def maximum_level(self) -> int:
        return int(np.max(self.action_level))

    def time_share(self) -> dict[int, float]:
        """Fraction of the time (0–1) spent in each action level (every level listed)."""
        total = float(np.sum(self.weights))
        return {band.level: float(np.sum(self.weights[self.action_level == band.level]) / total)
                for band in self.levels}

    def to_dict(self, *, frames: bool = True) -> dict[str, Any]:
        label, unit, high_is_bad = SCORES[self.name]
        worst = self.worst_frame
        out: dict[str, Any] = {
            "score_name": label,
            "unit": unit,
            "high_is_bad": high_is_bad,
            "maximum": self.maximum,
            "maximum_action_level": self.maximum_level,
            "worst_frame": worst,
            "time_share": {str(k): v for k, v in self.time_share().items()},
            "levels": {str(b.level): b.label for b in self.levels},
            "thresholds": _jsonable(dict(self.thresholds)),
            "notes": list(self.notes),
            "worst": _result_dict(self.results[worst]),
        }
        if frames:
            out["score"] = [float(v) for v in self.score]
            out["action_level"] = [int(v) for v in self.action_level]
            out["columns"] = {k: [float(x) for x in v] for k, v in self.columns.items()}
        return out


@dataclass(frozen=True)
class Assessment:
    """Every method's scores for one posture or one motion.

    Attributes:
        model: The body assessed.
        times: Frame times, shape (n_frames,) [s] (0 for a single posture).
        q: Joint values per frame, shape (n_frames, n_dof) [rad, m].
        methods: ``{method: MethodSeries}`` in the order asked.
        inputs: What was assumed: load, source file, duration of a held posture, ...
        is_motion: True for a motion (several frames over time).
    """

    model: Model
    times: np.ndarray
    q: np.ndarray
    methods: Mapping[str, MethodSeries]
    inputs: Mapping[str, Any]
    is_motion: bool

    @property
    def n_frames(self) -> int:
        return len(self.times)

    def model_summary(self) -> dict[str, Any]:
        """Sex, stature [m], body mass [kg], percentile and source of the body."""
        a = self.model.anthropometry
        return {"sex": a.sex, "stature_m": float(a.stature), "body_mass_kg": float(a.body_mass),
                "percentile": None if a.percentile is None else float(a.percentile),
                "source": a.source}

    def to_dict(self, *, frames: bool = True) -> dict[str, Any]:
        """The whole assessment as JSON-ready data (per-frame histories when ``frames``)."""
        out: dict[str, Any] = {
            "format": "vitruvian-assessment",
            "version": 1,
            "kind": "motion" if self.is_motion else "posture",
            "n_frames": self.n_frames,
            "model": self.model_summary(),
            "inputs": _jsonable(dict(self.inputs)),
            "methods": {name: series.to_dict(frames=frames)
                        for name, series in self.methods.items()},
        }
        if frames:
            out["times"] = [float(t) for t in self.times]
        return out

    def to_json(self, path: str | Path | None = None, *, frames: bool = True) -> str:
        """The JSON text of :meth:`to_dict`; written atomically to ``path`` when given."""
        text = json.dumps(self.to_dict(frames=frames), indent=1, allow_nan=False)
        if path is not None:
            from vitruvian.io.atomic import write_text_atomic

            write_text_atomic(path, text + "\n")
        return text

    def table(self) -> tuple[list[str], np.ndarray]:
        """The per-frame table: column names and an (n_frames, n_columns) array."""
        names = ["frame", "t_s"]
        cols: list[np.ndarray] = [np.arange(self.n_frames, dtype=float), self.times]
        for name, series in self.methods.items():
            unit = SCORES[name][1]
            suffix = {"N": "_N", "%": "_pct", "% MVC": "_pct_mvc"}.get(unit, "")
            names += [f"{name}_score{suffix}", f"{name}_action_level"]
            cols += [series.score, series.action_level.astype(float)]
            for key, values in series.columns.items():
                names.append(f"{name}_{key}")
                cols.append(values)
        return names, np.column_stack(cols)

    def to_csv(self, path: str | Path) -> Path:
        """Write one row per frame and one column per score (atomically)."""
        from vitruvian.io.atomic import atomic_write

        names, data = self.table()
        integer = [n in ("frame",) or n.endswith("_action_level") or
                   bool(np.all(np.equal(np.mod(data[:, k], 1), 0)) and not n.startswith("t_"))
                   for k, n in enumerate(names)]
        with atomic_write(path, newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(names)
            for row in data:
                writer.writerow([str(int(v)) if whole else f"{v:.6g}"
                                 for v, whole in zip(row, integer, strict=True)])
        return Path(path)


def format_score(value: float, unit: str) -> str:
    """A score as the report prints it: forces to 1 N, percentages to 0.1 %, scores as is."""
    if unit == "N":
        return f"{value:.0f} N"
    if unit:
        return f"{value:.1f} {unit}"
    return f"{value:g}"


# --------------------------------------------------------------------------- assessment
def assess(model: Model, q: Any, *, methods: Sequence[str] = METHODS, load_kg: float = 0.0,
           times: Any = None, dq: Any = None, ddq: Any = None, torques: Any = None,
           duration: float | None = None, inputs: Mapping[str, Any] | None = None,
           **method_options: Mapping[str, Any]) -> Assessment:
    """Score a posture or a motion with every method in ``methods``.

    Args:
        model: The body.
        q: One posture (n_dof,) or a motion (n_frames, n_dof) [rad, m]; a State is accepted.
        methods: Any of :data:`METHODS`.
        load_kg: Mass held in the hands [kg], shared equally by both palms (RULA/REBA force
            score, OWAS load digit, L5/S1 and strength moments, joint torques).
        times: Frame times (n_frames,) [s] of a motion; default 0, 1, 2, ... s.
        dq, ddq: Joint velocities and accelerations (n_frames, n_dof) of a motion (L5/S1 with
            inertia; inverse dynamics for fatigue when ``torques`` is missing).
        torques: Joint torques (n_frames, n_dof) [N·m] of a motion (fatigue).
        duration: How long a single posture is held [s] (fatigue of a held posture;
            default 60 s).
        inputs: Extra facts to record with the result (e.g. the source file).
        **method_options: Options per method, keyed by the method name, e.g.
            ``rula={"muscle_use": True}``; passed unchanged to that method.

    Returns:
        An :class:`Assessment`.

    Raises:
        ProblemError: An unknown method or option group, or a negative load.
        LimitError: A joint angle outside the model's (anatomical) limits.
    """
    chosen = check_methods(methods)
    for key in method_options:
        if key not in METHODS:
            close = difflib.get_close_matches(key, METHODS, n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise ProblemError(f"unknown option group {key!r}.{hint} Options are given per "
                               f"method: {', '.join(METHODS)}.")
        if key not in chosen:
            raise ProblemError(f"options were given for {key!r}, which is not among the "
                               f"methods {list(chosen)}.")
    load_kg = check_load(load_kg)
    if isinstance(q, State):
        q = q.q
    Q = np.asarray(q, dtype=float)
    is_motion = Q.ndim == 2
    Q = np.atleast_2d(Q)
    if Q.ndim != 2 or Q.shape[1] != model.n_dof:
        raise ProblemError(f"q has shape {np.shape(q)}; expected ({model.n_dof},) for a posture "
                           f"or (n_frames, {model.n_dof}) for a motion.")
    check_ranges(model, Q)
    n = len(Q)
    if times is None:
        t = np.arange(n, dtype=float)
    else:
        t = np.asarray(times, dtype=float).reshape(-1)
        if t.shape != (n,):
            raise ProblemError(f"times has {t.size} values; expected one per frame ({n}).")
        if n > 1 and np.any(np.diff(t) <= 0):
            raise ProblemError("times must increase from frame to frame.")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise ProblemError(f"duration {duration!r} s must be a positive number of seconds.")
    arrays = {}
    for label, value in (("dq", dq), ("ddq", ddq), ("torques", torques)):
        if value is not None:
            a = np.atleast_2d(np.asarray(value, dtype=float))
            if a.shape != Q.shape:
                raise ProblemError(f"{label} has shape {a.shape}; expected {Q.shape}.")
            arrays[label] = a
    context = _Context(model=model, Q=Q, times=t, is_motion=is_motion, load_kg=load_kg,
                       dq=arrays.get("dq"), ddq=arrays.get("ddq"), torques=arrays.get("torques"),
                       duration=duration, weights=frame_weights(t) if n > 1 else np.ones(1))
    series = {}
    for name in chosen:
        options = dict(method_options.get(name, {}))
        series[name] = _RUNNERS[name](context, options)
    record = {"methods": list(chosen), "load_kg": load_kg, "n_frames": n,
              "duration_s": float(t[-1] - t[0]) if is_motion else duration,
              "dof_limits_checked": True, **dict(inputs or {})}
    return Assessment(model=model, times=t, q=Q, methods=series, inputs=record,
                      is_motion=is_motion)


def check_methods(methods: Sequence[str] | str) -> tuple[str, ...]:
    """Validate a method list (or a comma-separated string); returns them in report order."""
    if isinstance(methods, str):
        methods = [m.strip() for m in methods.split(",") if m.strip()]
    names = [str(m).strip().lower() for m in methods]
    if not names:
        raise ProblemError(f"no method given; choose from {', '.join(METHODS)}.")
    for name in names:
        if name not in METHODS:
            close = difflib.get_close_matches(name, METHODS, n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise ProblemError(f"unknown method {name!r}.{hint} Known methods: "
                               f"{', '.join(METHODS)}.")
    return tuple(m for m in METHODS if m in names)


def check_load(load_kg: Any) -> float:
    """A hand load [kg] ≥ 0 as a float, or ProblemError."""
    try:
        value = float(load_kg)
    except (TypeError, ValueError) as err:
        raise ProblemError(f"load {load_kg!r} must be a number of kilograms.") from err
    if not math.isfinite(value) or value < 0:
        raise ProblemError(f"load {load_kg!r} kg must be zero or more (the mass held in the "
                           f"hands).")
    return value


def check_ranges(model: Model, Q: np.ndarray, *, tolerance: float = 1e-6) -> None:
    """Raise LimitError for the first joint value outside the model's anatomical limits."""
    lower, upper = model.lower - tolerance, model.upper + tolerance
    bad = (lower > Q) | (upper < Q) | ~np.isfinite(Q)
    if not np.any(bad):
        return
    frame, k = (int(i) for i in np.argwhere(bad)[0])
    dof = model.dofs[k]
    value = Q[frame, k]
    where = f" at frame {frame}" if len(Q) > 1 else ""
    if dof.kind == "revolute":
        raise LimitError(f"joint {dof.name!r}{where}: {math.degrees(value):.1f}° is outside its "
                         f"anatomical range [{math.degrees(dof.lower):.1f}°, "
                         f"{math.degrees(dof.upper):.1f}°].")
    raise LimitError(f"joint {dof.name!r}{where}: {value:.4g} {dof.unit} is outside its range "
                     f"[{dof.lower:.4g}, {dof.upper:.4g}] {dof.unit}.")


def frame_weights(times: np.ndarray) -> np.ndarray:
    """The time each frame stands for [s]: half the interval to each neighbour."""
    t = np.asarray(times, dtype=float)
    if len(t) == 1:
        return np.ones(1)
    gaps = np.diff(t)
    w = np.zeros(len(t))
    w[:-1] += gaps / 2
    w[1:] += gaps / 2
    return w


# --------------------------------------------------------------------------- method runners
@dataclass
class _Context:
    model: Model
    Q: np.ndarray
    times: np.ndarray
    is_motion: bool
    load_kg: float
    dq: np.ndarray | None
    ddq: np.ndarray | None
    torques: np.ndarray | None
    duration: float | None
    weights: np.ndarray
    cache: dict[str, Any] = field(default_factory=dict)

    def shared_torques(self, options: Mapping[str, Any]) -> np.ndarray | None:
        """Joint torques of every frame with the hand load and the feet on the floor, computed
        once and shared by L5/S1 and strength (None when ``options`` change the loads)."""
        if any(key in options for key in ("tau", "loads", "grip", "gravity", "support")):
            return None
        if "torques" not in self.cache:
            from vitruvian.ergonomics.l5s1 import body_torques, hand_loads

            motion = self.is_motion and self.dq is not None and self.ddq is not None
            self.cache["torques"] = np.asarray(body_torques(
                self.model, self.Q, dq=self.dq if motion else None,
                ddq=self.ddq if motion else None, loads=hand_loads(self.load_kg),
                support="feet"))
        return self.cache["torques"]

    def hand_loads(self) -> list[Any]:
        from vitruvian.dynamics import PointMass

        if self.load_kg <= 0:
            return []
        half = self.load_kg / 2
        return [PointMass("right_palm", half), PointMass("left_palm", half)]


def _accepts(fn: Callable[..., Any], name: str) -> bool:
    try:
        parameters = inspect.signature(fn).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins
        return False
    return name in parameters or any(p.kind is p.VAR_KEYWORD for p in parameters.values())


def _with_defaults(fn: Callable[..., Any], options: dict[str, Any],
                   defaults: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` plus each default the function accepts and the user did not give."""
    out = dict(options)
    for key, value in defaults.items():
        if key not in out and _accepts(fn, key):
            out[key] = value
    return out


def _observational(name: str, series_fn_name: str, context: _Context,
                   options: dict[str, Any]) -> MethodSeries:
    module = __import__(f"vitruvian.ergonomics.{name}", fromlist=[series_fn_name])
    series_fn = getattr(module, series_fn_name)
    options = _with_defaults(series_fn, options, {"load_kg": context.load_kg})
    results = series_fn(context.model, context.Q, **options)
    if len(results) != len(context.Q):
        raise RuntimeError(f"{series_fn_name} returned {len(results)} results for "
                           f"{len(context.Q)} frames")
    arrays = getattr(results, "scores", None)
    arrays = arrays if isinstance(arrays, Mapping) else {}
    codes: Sequence[Any] | None = None
    if callable(getattr(results, "part_scores", None)) and \
            np.ndim(getattr(results, "score", 0.0)) == 1:
        # a series held as arrays (RulaSeries, RebaSeries, OwasSeries): no per-frame objects
        score = np.asarray(results.score, dtype=float)
        level = np.asarray(results.action_level, dtype=int)
        part_scores = {k: np.asarray(v, dtype=float) for k, v in results.part_scores().items()}
        columns: dict[str, np.ndarray] = {
            f"score_{side}": np.asarray(arrays[f"score_{side}"], dtype=float)
            for side in ("right", "left") if f"score_{side}" in arrays}
        codes = getattr(results, "codes", None)
        first = results[0]
    else:
        results = tuple(results)
        first = results[0]
        score = np.array([float(r.score) for r in results])
        level = np.array([int(_level_of(r)) for r in results])
        parts = sorted({k for r in results for k in r.part_scores})
        part_scores = {k: np.array([float(r.part_scores.get(k, np.nan)) for r in results])
                       for k in parts}
        columns = {}
        for side in ("right", "left"):
            values = [_side_score(r, side) for r in results]
            if all(v is not None for v in values):
                columns[f"score_{side}"] = np.array(values, dtype=float)
        found = [getattr(r, "code", None) for r in results]
        codes = found if all(c is not None for c in found) else None
    if name == "owas" and codes is not None:
        columns["code"] = np.array([float(str(c).replace("-", "")) for c in codes])
    columns.update({f"part_{k}": v for k, v in part_scores.items()})
    thresholds = _thresholds(first, {k: v for k, v in options.items() if k != "load_kg"})
    return MethodSeries(name, score, level, columns, part_scores, results, thresholds,
                        context.weights)


def _level_of(result: Any) -> int:
    for attr in ("action_level", "action_category", "risk_level"):
        if hasattr(result, attr):
            return int(getattr(result, attr))
    raise AttributeError(f"{type(result).__name__} has no action level")


def _side_score(result: Any, side: str) -> float | None:
    for attr in (side, f"{side}_side", f"side_{side}"):
        value = getattr(result, attr, None)
        if value is not None:
            score = getattr(value, "score", value)
            try:
                return float(score)
            except (TypeError, ValueError):
                return None
    sides = getattr(result, "sides", None)
    if isinstance(sides, Mapping) and side in sides:
        value = getattr(sides[side], "score", sides[side])
        return None if value is None else float(value)
    return None


def _thresholds(result: Any, options: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for attr in ("thresholds", "inputs", "options", "parameters"):
        value = getattr(result, attr, None)
        if isinstance(value, Mapping):
            out.update(value)
        elif value is not None and hasattr(value, "__dataclass_fields__"):
            from dataclasses import asdict

            out.update(asdict(value))
    out.update({k: v for k, v in options.items() if k not in out})
    return out


def _run_rula(context: _Context, options: dict[str, Any]) -> MethodSeries:
    return _observational("rula", "rula_series", context, options)


def _run_reba(context: _Context, options: dict[str, Any]) -> MethodSeries:
    return _observational("reba", "reba_series", context, options)


def _run_owas(context: _Context, options: dict[str, Any]) -> MethodSeries:
    return _observational("owas", "owas_series", context, options)


def _run_l5s1(context: _Context, options: dict[str, Any]) -> MethodSeries:
    from vitruvian.ergonomics import l5s1

    fn = l5s1.l5s1_load
    extra: dict[str, Any] = {}
    if context.is_motion and context.dq is not None and context.ddq is not None:
        extra = {"dq": context.dq, "ddq": context.ddq}
    options = _with_defaults(fn, options, {"hand_load_kg": context.load_kg, **extra})
    tau = context.shared_torques(options)
    result = fn(context.model, context.Q, **options) if tau is None else \
        fn(context.model, context.Q, **options, tau=tau)
    n = len(context.Q)
    def column(value: Any) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()

    compression = column(result.compression_N)
    columns = {"compression_N": compression, "shear_ap_N": column(result.shear_ap_N),
               "shear_lateral_N": column(result.shear_lateral_N),
               "shear_N": column(result.shear_N),
               "extensor_moment_Nm": column(result.extensor_moment_Nm),
               "muscle_force_N": column(result.muscle_force_N)}
    frames = _frames_of(result, n)
    action, permissible = float(result.action_limit_N), float(result.maximum_limit_N)
    level = np.where(compression >= permissible, 3, np.where(compression >= action, 2, 1))
    thresholds = {"action_limit_N": action, "permissible_limit_N": permissible,
                  "muscle_moment_arm_m": result.muscle_moment_arm_m,
                  **_thresholds(result, options)}
    thresholds.pop("dq", None)
    thresholds.pop("ddq", None)
    notes = ("with inertia (velocities and accelerations of the motion)",) if extra else \
        ("static (no inertia)",)
    return MethodSeries("l5s1", compression, level.astype(int), columns, {}, tuple(frames),
                        thresholds, context.weights, notes)


#: DEFAULT strength design / upper limits [% capable] per sex (3DSSPP's "NIOSH" defaults as
#: restated from NIOSH 1981; unverified against the original — keyword options).
STRENGTH_LIMITS: dict[str, tuple[float, float]] = {"male": (99.0, 25.0), "female": (75.0, 1.0)}


def _run_strength(context: _Context, options: dict[str, Any]) -> MethodSeries:
    from vitruvian.ergonomics import strength

    fn = strength.percent_capable
    sex = context.model.anthropometry.sex
    design_default, upper_default = STRENGTH_LIMITS.get(sex, STRENGTH_LIMITS["male"])
    design = float(options.pop("design_limit_pct", design_default))
    upper = float(options.pop("upper_limit_pct", upper_default))
    if not 0 <= upper <= design <= 100:
        raise ProblemError(f"strength limits: upper_limit_pct {upper:g} ≤ design_limit_pct "
                           f"{design:g} must hold within 0–100 %.")
    extra: dict[str, Any] = {}
    if context.is_motion and context.dq is not None and context.ddq is not None:
        extra = {"dq": context.dq, "ddq": context.ddq}
    options = _with_defaults(fn, options, {"hand_load_kg": context.load_kg,
                                           "sex": sex if sex in ("male", "female") else "male",
                                           **extra})
    tau = context.shared_torques(options)
    result = fn(context.model, context.Q, **options) if tau is None else \
        fn(context.model, context.Q, **options, tau=tau)
    n = len(context.Q)
    capable = np.broadcast_to(np.asarray(result.percent_capable, dtype=float), (n,)).copy()
    level = np.where(capable >= design, 1, np.where(capable >= upper, 2, 3))
    columns: dict[str, np.ndarray] = {"percent_capable": capable}
    for joint in getattr(result, "joints", ()):
        values = np.broadcast_to(np.asarray(joint.percent_capable, dtype=float), (n,))
        if np.any(np.isfinite(values)):
            columns[f"capable_{joint.name}"] = values.copy()
    used = {k: v for k, v in options.items() if k not in ("dq", "ddq", "loads", "norms")}
    thresholds = {"design_limit_pct": design, "upper_limit_pct": upper, **used}
    sources = sorted({j.source for j in getattr(result, "joints", ()) if j.source})
    notes = [f"strength norms: {'; '.join(sources)}"] if sources else []
    missing = getattr(result, "missing", ())
    if missing:
        notes.append("no population norm for: " + ", ".join(missing))
    if extra:
        notes.append("demand with inertia (velocities and accelerations of the motion)")
    return MethodSeries("strength", capable, level.astype(int), columns, {},
                        _frames_of(result, n), thresholds, context.weights, tuple(notes))


def _run_fatigue(context: _Context, options: dict[str, Any]) -> MethodSeries:
    from vitruvian.ergonomics import fatigue
    from vitruvian.ergonomics.l5s1 import body_torques, hand_loads

    model = context.model
    notes: list[str] = []
    sex = model.anthropometry.sex if model.anthropometry.sex in ("male", "female") else "male"
    options = _with_defaults(fatigue.fatigue_from_torques, options, {"sex": sex})
    if context.is_motion:
        tau = context.torques
        times = context.times
        if tau is None or not np.any(tau):
            if context.dq is None or context.ddq is None:
                raise InputError("fatigue needs joint torques: the motion has none and no "
                                 "velocities/accelerations to compute them; predict it with "
                                 "'vitruvian motion' (which writes torques) or leave out "
                                 "the fatigue method.")
            tau = np.asarray(body_torques(model, context.Q, dq=context.dq, ddq=context.ddq,
                                          loads=hand_loads(context.load_kg), support="feet"))
            notes.append("torques by inverse dynamics with the hand load and the feet on "
                         "the floor")
        else:
            notes.append("torques from the motion file (with the loads it was predicted for)")
        history = fatigue.fatigue_from_torques(times, tau, model.dof_names,
                                               source="the motion", **options)
        rows = np.arange(len(times))
    else:
        duration = 60.0 if context.duration is None else float(context.duration)
        static = np.asarray(body_torques(model, context.Q[0],
                                         loads=hand_loads(context.load_kg), support="feet"))
        steps = max(2, math.ceil(duration / 0.5) + 1)
        times = np.linspace(0.0, duration, steps)
        history = fatigue.fatigue_from_torques(times, np.tile(static, (steps, 1)),
                                               model.dof_names, source="the posture",
                                               **options)
        rows = np.array([steps - 1])               # the state at the end of the hold
        notes.append(f"held posture: static torques held for {duration:g} s (3CC model); "
                     f"values at the end of the hold")
    capacity = 100.0 * np.asarray(history.residual_capacity)[rows]          # (n, nj) % MVC
    demand = 100.0 * np.asarray(history.target_load)[rows]
    sustainable = 100.0 * np.array([p.sustainable_load for p in history.parameters])
    weakest = np.argmin(capacity - demand, axis=1)
    n = len(rows)
    score = capacity[np.arange(n), weakest]
    failing = np.any(capacity < demand - 1e-9, axis=1)
    above = np.any(demand > sustainable[None, :] + 1e-9, axis=1)
    level = np.where(failing, 3, np.where(above, 2, 1))
    columns: dict[str, np.ndarray] = {"residual_capacity_pct_mvc": score,
                                      "demand_pct_mvc": demand[np.arange(n), weakest]}
    for j, name in enumerate(history.names):
        columns[f"capacity_{name}_pct_mvc"] = capacity[:, j]
        columns[f"demand_{name}_pct_mvc"] = demand[:, j]
    thresholds: dict[str, Any] = {
        "model": "three-compartment (Xia & Frey-Law 2008), rates of Frey-Law et al. 2012",
        "sustainable_load_pct_mvc": {name: float(v) for name, v in
                                     zip(history.names, sustainable, strict=True)},
        "rates_per_s": {name: {"F": p.F, "R": p.R, "r": p.r}
                        for name, p in zip(history.names, history.parameters, strict=True)},
        **{k: v for k, v in options.items() if k not in ("norms", "mvc")}}
    if not context.is_motion:
        thresholds["duration_s"] = float(times[-1])
        thresholds["endurance_time_s"] = {
            name: fatigue.endurance_time(float(min(tl, 1.0)), p)
            for name, tl, p in zip(history.names, np.asarray(history.target_load)[-1],
                                   history.parameters, strict=True)}
    failures = {name: t for name, t in zip(history.names, history.time_to_failure, strict=True)
                if t is not None}
    if failures:
        notes.append("task failure (capacity below demand) at: " + ", ".join(
            f"{k} {v:.3g} s" for k, v in failures.items()))
    overloaded = [name for name, o in zip(history.names, history.overload, strict=True) if o]
    if overloaded:
        notes.append("demand above the mean strength (clipped to 100 % MVC): "
                     + ", ".join(overloaded))
    return MethodSeries("fatigue", score, level.astype(int), columns, {}, [history] * n,
                        thresholds, context.weights, tuple(notes))


def _frames_of(result: Any, n: int) -> list[Any]:
    """Per-frame results from a list, a batch result with ``frames``, or a single result."""
    if isinstance(result, (list, tuple)):
        frames = list(result)
    elif hasattr(result, "frames"):
        frames = list(result.frames)
    elif n == 1:
        frames = [result]
    else:
        frames = [_FrameView(result, k, n) for k in range(n)]
    if len(frames) != n:
        raise RuntimeError(f"a method returned {len(frames)} frames for {n}")
    return frames


class _FrameView:
    """One frame of a batch result whose fields are arrays over the frames."""

    def __init__(self, batch: Any, index: int, n: int) -> None:
        self._batch, self._index, self._n = batch, index, n

    def _pick(self, value: Any) -> Any:
        """The frame's entry of a per-frame array; records (dicts) are searched inside."""
        if isinstance(value, Mapping):
            return {k: self._pick(v) for k, v in value.items()}
        if isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            return [self._pick(v) for v in value]
        if isinstance(value, (np.ndarray, list)) and len(value) == self._n:
            return value[self._index]
        return value

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._batch, name)
        if isinstance(value, Mapping):
            return {k: self._pick(v) for k, v in value.items()}
        return self._pick(value)

    def to_dict(self) -> dict[str, Any]:
        data = _result_dict(self._batch)
        return {k: self._pick(v) for k, v in data.items()}

    def __repr__(self) -> str:
        return f"<frame {self._index} of {type(self._batch).__name__}>"


def _overall_capable(result: Any) -> float:
    for attr in ("overall", "percent_capable", "minimum", "capable"):
        value = getattr(result, attr, None)
        if value is not None and np.ndim(value) == 0:
            return float(value)
    joints = _per_joint(result)
    if joints:
        return min(joints.values())
    raise AttributeError(f"{type(result).__name__} has no overall % capable")


def _per_joint(result: Any) -> dict[str, float]:
    for attr in ("per_joint", "joints", "by_joint", "capable_by_joint"):
        value = getattr(result, attr, None)
        if isinstance(value, Mapping):
            return {str(k): float(getattr(v, "percent_capable", v) or np.nan)
                    for k, v in value.items()}
    return {}


_RUNNERS: dict[str, Callable[[_Context, dict[str, Any]], MethodSeries]] = {
    "rula": _run_rula, "reba": _run_reba, "owas": _run_owas, "l5s1": _run_l5s1,
    "strength": _run_strength, "fatigue": _run_fatigue,
}


def _result_dict(result: Any) -> Any:
    if hasattr(result, "to_dict"):
        return _jsonable(result.to_dict())
    return _jsonable(result)


def _jsonable(value: Any) -> Any:
    """Plain JSON types (arrays → lists, non-finite → None, dataclasses → dicts)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(float(value)) else None
    if value is None or isinstance(value, str):
        return value
    if hasattr(value, "to_dict"):
        return _jsonable(value.to_dict())
    if hasattr(value, "__dataclass_fields__"):
        from dataclasses import asdict

        return _jsonable(asdict(value))
    if hasattr(value, "value") and isinstance(value.value, (str, int)):
        return value.value                        # enums
    return str(value)


# --------------------------------------------------------------------------- input files
@dataclass(frozen=True)
class LoadedInput:
    """What ``vitruvian assess INPUT`` read.

    Attributes:
        kind: ``"posture"``, ``"posture result"``, ``"task"``, ``"motion task"`` or
            ``"motion"``.
        model: The body (from the file when it records one, else the body options).
        q: (n_dof,) for a posture, (n_frames, n_dof) for a motion [rad, m].
        times, dq, ddq, torques: Motion arrays (``None`` for a posture or when absent).
        source: The file.
        load_kg: The hand load the file states (task/motion dynamics loads), or ``None``.
        notes: How the input was obtained (e.g. "predicted from the task file").
    """

    kind: str
    model: Model
    q: np.ndarray
    source: Path
    times: np.ndarray | None = None
    dq: np.ndarray | None = None
    ddq: np.ndarray | None = None
    torques: np.ndarray | None = None
    load_kg: float | None = None
    notes: tuple[str, ...] = ()

    @property
    def is_motion(self) -> bool:
        return self.q.ndim == 2



def load_input(path: str | Path, *, model: Model | None = None,
               build_model: Callable[[], Model] | None = None) -> LoadedInput:
    """Read a posture file, a posture result, a task file (predicted) or a motion file.

    Args:
        path: The file.
        model: The body for files that do not record one (posture files and results).
        build_model: Called for the body when ``model`` is None and the file has none.

    Raises:
        InputError: A missing or unreadable file, an unknown layout, a posture result that did
            not converge, a task that cannot be met.
        LimitError: A joint value outside the model's limits.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"input file {str(path)!r} does not exist.")
    if path.is_dir():
        raise InputError(f"input {str(path)!r} is a folder; give a posture, task or motion file.")
    from vitruvian.posture.taskfile import read_task_data

    data = read_task_data(path)
    if not isinstance(data, dict):
        raise InputError(f"input file {str(path)!r}: expected an object (a posture, task or "
                         f"motion file), got {type(data).__name__}.")

    def body() -> Model:
        if model is not None:
            return model
        if build_model is not None:
            return build_model()
        return Model.from_anthropometry()

    if data.get("format") == "vitruvian-motion" or isinstance(data.get("frames"), list):
        return _load_motion_file(path, data, body)
    if "joints" in data:
        kind = "posture result" if "status" in data else "posture"
        if kind == "posture result" and data["status"] not in ("converged", "acceptable"):
            raise InputError(f"posture result {str(path)!r} has status {data['status']!r}; an "
                             f"unconverged posture is not scored (re-predict it first).")
        from vitruvian.io.posture_file import posture_from_dict

        recorded = data.get("human") if model is None and build_model is None else None
        notes: tuple[str, ...] = ()
        if isinstance(recorded, dict):      # a posture result records the body it was for
            m = _recorded_body(recorded, where=f"{kind} file {str(path)!r}")
            notes = ("body from the posture result's 'human'",)
        else:
            m = body()
        state = posture_from_dict(m, data, where=f"{kind} file {str(path)!r}")
        return LoadedInput(kind=kind, model=m, q=np.array(state.q), source=path,
                           notes=notes)
    if "targets" in data or "human" in data:
        return predict_task(path, motion=task_kind(data) == "motion")
    raise InputError(f"input file {str(path)!r} is not a posture file ('joints'), a posture "
                     f"result, a task file ('targets') or a motion file ('frames').")


def _recorded_body(human: dict[str, Any], *, where: str) -> Model:
    """The model a posture result's ``human`` block describes (sex, stature [m], body mass
    [kg]); a result of a measured person's model file is rebuilt from its stature and mass
    only (give --model for the exact body)."""
    try:
        sex = str(human["sex"])
        stature, mass = float(human["stature"]), float(human["body_mass"])
    except (KeyError, TypeError, ValueError) as err:
        raise InputError(f"{where}: 'human' must give sex, stature (m) and body_mass (kg); got "
                         f"{human!r}.") from err
    return Model.from_anthropometry(sex=sex, stature=stature, body_mass=mass)


def predict_task(path: Path, *, data: dict[str, Any] | None = None, model: Model | None = None,
                 note: str | None = None, motion: bool = False) -> LoadedInput:
    """Predict a posture (or, with ``motion``, a motion) task file for scoring.

    Args:
        path: The task file.
        data: Its content, when already read (and e.g. its ``human`` overridden).
        model: The body, replacing the task's ``human`` (e.g. from the body options).
        note: An extra line for :attr:`LoadedInput.notes` (e.g. where the body came from).

    Raises:
        NotConverged: the task cannot be met; nothing is scored.
    """
    from vitruvian.errors import NotConverged

    extra = (note,) if note else ()
    if motion:
        from vitruvian.motion.taskfile import parse_motion_task
        from vitruvian.posture.taskfile import read_task_data

        mtask = parse_motion_task(read_task_data(path) if data is None else data,
                                  where=f"task file {str(path)!r}", base=path.parent,
                                  model=model)
        moved = mtask.problem.solve(allow_failure=True)
        if not moved.status.ok:
            raise NotConverged(f"motion task {str(path)!r}: the motion could not be predicted "
                               f"({moved.status.value}); nothing is scored.", moved)
        load = _task_load_kg(getattr(mtask.spec, "dynamics", None))
        return LoadedInput(kind="motion task", model=mtask.model, q=np.array(moved.q),
                           source=path, times=np.array(moved.times), dq=np.array(moved.dq),
                           ddq=np.array(moved.ddq), torques=np.array(moved.tau), load_kg=load,
                           notes=("motion predicted from the task file", *extra))
    from vitruvian.posture.taskfile import parse_task, read_task_data

    task = parse_task(read_task_data(path) if data is None else data,
                      where=f"task file {str(path)!r}", base=path.parent, model=model)
    result = task.problem.solve(allow_failure=True)
    if not result.status.ok:
        raise NotConverged(f"task {str(path)!r}: the posture could not be predicted "
                           f"({result.status.value}: {result.message}); nothing is scored.",
                           result)
    return LoadedInput(kind="task", model=task.model, q=np.array(result.q), source=path,
                       notes=(f"posture predicted from the task file ({result.solver}, "
                              f"{result.status.value})", *extra))


def _task_load_kg(dynamics: Any) -> float | None:
    if dynamics is None:
        return None
    loads = getattr(dynamics, "loads", None) or []
    masses = [float(getattr(item, "mass", None) or 0.0) for item in loads]
    return float(sum(masses)) if masses else None


def _load_motion_file(path: Path, data: dict[str, Any], body: Callable[[], Model]
                      ) -> LoadedInput:
    from vitruvian.io.motion_file import read_motion

    motion = read_motion(path)
    recorded = motion.model()
    m = recorded if recorded is not None else body()
    notes = ["body from the motion file"] if recorded is not None else []
    index = {name: k for k, name in enumerate(m.dof_names)}
    unknown = [d for d in motion.dof_names if d not in index]
    if unknown:
        from vitruvian.errors import UnknownNameError

        raise UnknownNameError("DOF", unknown[0], m.dof_names,
                               where=f"motion file {str(path)!r}")
    n = len(motion.times)

    def full(values: np.ndarray, base: np.ndarray | None) -> np.ndarray:
        out = np.tile(np.zeros(m.n_dof) if base is None else base, (n, 1))
        for k, dof in enumerate(motion.dof_names):
            out[:, index[dof]] = values[:, k]
        return out

    frames = data["frames"]
    has = {key: any(isinstance(f, dict) and f.get(key) for f in frames)
           for key in ("velocities", "accelerations", "torques")}
    q = full(motion.q, np.asarray(m.neutral, dtype=float))
    dq = full(motion.dq, None) if has["velocities"] else None
    ddq = full(motion.ddq, None) if has["accelerations"] else None
    tau = full(motion.tau, None) if has["torques"] else None
    check_ranges(m, q)
    load = _file_load_kg(data)
    return LoadedInput(kind="motion", model=m, q=q, source=path, times=np.array(motion.times),
                       dq=dq, ddq=ddq, torques=tau, load_kg=load, notes=tuple(notes))


def _file_load_kg(data: Mapping[str, Any]) -> float | None:
    loads = data.get("loads")
    if isinstance(loads, list):
        masses = [float(item.get("mass", 0.0)) for item in loads if isinstance(item, dict)]
        return float(sum(masses)) if masses else None
    return None


__all__ = [
    "L5S1_ACTION_LIMIT",
    "L5S1_PERMISSIBLE_LIMIT",
    "LEVELS",
    "METHODS",
    "SCORES",
    "STRENGTH_LIMITS",
    "Assessment",
    "LevelBand",
    "LoadedInput",
    "MethodSeries",
    "assess",
    "check_load",
    "check_methods",
    "check_ranges",
    "format_score",
    "frame_weights",
    "load_input",
]

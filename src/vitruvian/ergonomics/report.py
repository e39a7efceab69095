"""One self-contained HTML report of an :class:`~vitruvian.ergonomics.assess.Assessment`.

The page loads nothing from the network: CSS is inline, plots are inline SVG (matplotlib) and
the shaded body pictures are base64 PNGs from the project's software rasteriser
(:mod:`vitruvian.render`). It shows the body (sex, stature, mass), the inputs, a summary
per method with its action level, the body coloured by part score (green → yellow → orange →
red, the colour bands CATIA/DELMIA and the RULA worksheets use), the part-score tables of both
sides, the thresholds each method used, and for a motion the time history of every score on
its action-level bands, the share of time per level and the per-frame scores.
"""

from __future__ import annotations

import base64
import datetime
import html
import io
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vitruvian.ergonomics.assess import LEVELS, SCORES, Assessment, MethodSeries, format_score
from vitruvian.errors import MissingDependency
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

Picture = Literal["skin", "stick", "none"]

#: Range (lowest, highest) of each body-part score, from the methods' scoring tables
#: (McAtamney & Corlett 1993, Fig. 1–3; Hignett & McAtamney 2000, Fig. 1–2; Karhu et al.
#: 1977); the colour of a part is its score's place in that range.
PART_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "rula": {"upper_arm": (1, 6), "lower_arm": (1, 3), "wrist": (1, 4), "wrist_twist": (1, 2),
             "neck": (1, 6), "trunk": (1, 6), "legs": (1, 2)},
    "reba": {"upper_arm": (1, 6), "lower_arm": (1, 2), "wrist": (1, 3), "neck": (1, 3),
             "trunk": (1, 5), "legs": (1, 4), "load": (0, 3), "coupling": (0, 3),
             "activity": (0, 3)},
    "owas": {"back": (1, 4), "arms": (1, 3), "legs": (1, 7), "load": (1, 3)},
}

#: Which model segments a body part colours (suffix ``_right``/``_left`` → that side).
_PART_SEGMENTS: dict[str, tuple[str, ...]] = {
    "upper_arm": ("{side}_clavicle", "{side}_upper_arm"),
    "lower_arm": ("{side}_forearm",),
    "wrist": ("{side}_hand", "{side}_*"),
    "neck": ("neck", "head"),
    "trunk": ("pelvis", "lower_trunk", "middle_trunk", "upper_trunk", "upper_thorax"),
    "back": ("pelvis", "lower_trunk", "middle_trunk", "upper_trunk", "upper_thorax"),
    "legs": ("right_thigh", "right_shank", "right_foot", "right_toes",
             "left_thigh", "left_shank", "left_foot", "left_toes"),
    "arms": ("right_clavicle", "right_upper_arm", "right_forearm", "right_hand", "right_*",
             "left_clavicle", "left_upper_arm", "left_forearm", "left_hand", "left_*"),
}

# green → yellow → orange → red (sRGB 0–1), at fractions 0, 1/3, 2/3, 1 of a part's range
_RAMP = np.array([[0.23, 0.62, 0.29], [0.89, 0.76, 0.11], [0.93, 0.54, 0.12],
                  [0.82, 0.23, 0.17]])
_NEUTRAL = (0.72, 0.72, 0.74)

#: Score values at which the action level changes (the bands drawn behind a time plot).
_BAND_EDGES: dict[str, tuple[float, ...]] = {
    "rula": (0.5, 2.5, 4.5, 6.5, 7.5),
    "reba": (0.5, 1.5, 3.5, 7.5, 10.5, 15.5),
    "owas": (0.5, 1.5, 2.5, 3.5, 4.5),
}


def score_colour(fraction: float) -> tuple[float, float, float]:
    """The green → yellow → orange → red colour (sRGB 0–1) of a fraction 0–1 of a range."""
    f = float(np.clip(fraction, 0.0, 1.0)) * 3
    i = min(int(f), 2)
    c = _RAMP[i] + (f - i) * (_RAMP[i + 1] - _RAMP[i])
    return float(c[0]), float(c[1]), float(c[2])


def _split_side(part: str) -> tuple[str, str]:
    """``("right", "upper_arm")`` from ``"upper_arm_right"``; ``("", part)`` without a side."""
    for side in ("right", "left"):
        if part.endswith("_" + side):
            return side, part[: -len(side) - 1]
    return "", part


def _hex(rgb: Sequence[float]) -> str:
    return "#" + "".join(f"{round(255 * float(np.clip(c, 0, 1))):02x}" for c in rgb)


def segment_colours(model: Model, method: str, part_scores: Mapping[str, float]
                    ) -> dict[str, tuple[float, float, float]]:
    """Colour of every segment from one frame's part scores of ``method`` (sRGB 0–1).

    Parts ending in ``_right``/``_left`` colour that side; segments no part covers are grey.
    """
    ranges = PART_RANGES.get(method, {})
    colours: dict[str, tuple[float, float, float]] = {}
    names = model.segment_names
    fingers = ("index", "middle", "ring", "little", "thumb")
    # broad parts first, so that a side's own part (its wrist) wins where they overlap
    for part in sorted(part_scores, key=lambda p: (p.endswith(("_right", "_left")), p)):
        score = float(part_scores[part])
        side, base = _split_side(part)
        if not np.isfinite(score) or base not in _PART_SEGMENTS:
            continue
        lo, hi = ranges.get(base, (1.0, max(score, 2.0)))
        rgb = score_colour((score - lo) / (hi - lo) if hi > lo else 0.0)
        for pattern in _PART_SEGMENTS[base]:
            sides = [side] if side else ["right", "left"]
            for s in sides if "{side}" in pattern else [""]:
                name = pattern.format(side=s)
                if name.endswith("*"):
                    prefix = name[:-1]
                    for n in names:
                        if n.startswith(prefix) and any(f in n for f in fingers):
                            colours[n] = rgb
                elif name in names:
                    colours[name] = rgb
    return colours


# --------------------------------------------------------------------------- pictures
def _matplotlib():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover
        raise MissingDependency("the ergonomics report", "plot", err) from err
    return plt


def _svg(fig: Any) -> str:
    plt = _matplotlib()
    buffer = io.StringIO()
    with plt.rc_context({"svg.fonttype": "none", "svg.hashsalt": "vitruvian"}):
        fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None})
    plt.close(fig)
    text = buffer.getvalue()
    text = re.sub(r"<\?xml[^>]*\?>\s*", "", text)
    text = re.sub(r"<!DOCTYPE[^>]*>\s*", "", text)
    text = re.sub(r"<metadata>.*?</metadata>\s*", "", text, flags=re.DOTALL)
    text = text.replace(' xmlns:xlink="http://www.w3.org/1999/xlink"', "")
    return text


def stick_figure_svg(model: Model, q: np.ndarray,
                     colours: Mapping[str, tuple[float, float, float]], *,
                     title: str = "") -> str:
    """A side and a front view of the skeleton along the body's heading (the pelvis's
    forward direction), each segment in its colour (inline SVG)."""
    plt = _matplotlib()
    from matplotlib.collections import LineCollection

    kin = Kinematics(model, np.asarray(q, dtype=float))
    lines = []
    for k, seg in enumerate(model.segments):
        T = kin.segment_pose(k)
        a = T[:3, 3]
        b = T[:3, :3] @ seg.tip + a
        lines.append((seg.name, a, b, seg.mass > 0))
        if seg.parent_segment is not None:
            parent = model.segment(seg.parent_segment)
            Tp = kin.segment_pose(parent.name)
            tip = Tp[:3, :3] @ parent.tip + Tp[:3, 3]
            if np.linalg.norm(tip - a) > 1e-6 and (seg.mass > 0 or seg.name.endswith("clavicle")):
                lines.append((seg.parent_segment, Tp[:3, 3], a, True))
    head = np.asarray(kin.position("head_top"))
    neck = np.asarray(kin.position("c7"))
    # Views along the body's own heading (a captured subject may face any lab direction):
    # the pelvis's forward axis, turned as it is turned from the neutral posture, made level.
    rest = Kinematics(model, np.asarray(model.neutral, dtype=float))
    pelvis = model.segments[0].name
    turn = np.asarray(kin.segment_pose(pelvis))[:3, :3] @ \
        np.asarray(rest.segment_pose(pelvis))[:3, :3].T
    forward = turn @ np.array([1.0, 0.0, 0.0])
    forward[2] = 0.0
    forward = forward / np.linalg.norm(forward) if np.linalg.norm(forward) > 1e-9 else \
        np.array([1.0, 0.0, 0.0])
    left = np.cross([0.0, 0.0, 1.0], forward)
    body = np.stack([forward, left, [0.0, 0.0, 1.0]])       # rows: body axes in the world

    def to_body(point: np.ndarray) -> np.ndarray:
        return body @ np.asarray(point, dtype=float)

    lines = [(name, to_body(a), to_body(b), heavy) for name, a, b, heavy in lines]
    head, neck = to_body(head), to_body(neck)
    pts = np.array([p for _, a, b, _ in lines for p in (a, b)] + [head])
    fig, axes = plt.subplots(1, 2, figsize=(4.4, 3.0), dpi=100)
    for ax, (view, (i, sign)) in zip(axes, (("side", (0, 1.0)), ("front", (1, 1.0))), strict=True):
        # far segments first (side view: the left side is behind; front: the back is behind)
        order = sorted(lines, key=lambda item: item[1][1] if view == "side" else item[1][0])
        segments = [[(sign * a[i], a[2]), (sign * b[i], b[2])] for _, a, b, _ in order]
        ax.add_collection(LineCollection(
            segments, colors=[colours.get(name, _NEUTRAL) for name, *_ in order],
            linewidths=[5.0 if heavy else 2.0 for *_, heavy in order], capstyle="round"))
        c = colours.get("head", _NEUTRAL)
        centre = (neck + head) / 2
        radius = 0.55 * np.linalg.norm(head - neck)
        ax.add_patch(plt.Circle((sign * centre[i], centre[2]), radius, color=c, alpha=0.9))
        lo, hi = pts.min(0), pts.max(0)
        ax.axhline(0.0, color="#bbbbbb", lw=1)
        span = max(hi[2] - min(lo[2], 0.0), hi[i] - lo[i]) / 2 + 0.12
        mid_h = (hi[i] + lo[i]) / 2
        mid_v = (hi[2] + min(lo[2], 0.0)) / 2
        ax.set_xlim(sign * mid_h - span, sign * mid_h + span)
        ax.set_ylim(mid_v - span, mid_v + span)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_visible(False)
        ax.set_title("side (forward →)" if view == "side" else "front (body's left →)",
                     fontsize=9, color="#555555")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.92, wspace=0.02)
    return _svg(fig)


def skin_picture_png(model: Model, q: np.ndarray,
                     colours: Mapping[str, tuple[float, float, float]], *,
                     view: str = "iso", width: int = 480, height: int = 560) -> bytes:
    """The shaded skin, each vertex in the colour of its main segment (PNG bytes)."""
    from vitruvian.render.raster import render_meshes, skin_scene_mesh, write_png
    from vitruvian.skin.skin import build_skin

    skin = build_skin(model, cache=True)
    vertices = skin.pose(model, np.asarray(q, dtype=float))
    mesh = skin_scene_mesh(np.asarray(vertices, float), skin.faces, skin.vertices, "solid")
    main = skin.joints[np.arange(len(skin.joints)), np.argmax(skin.weights, axis=1)]
    palette = np.array([colours.get(name, _NEUTRAL) for name in skin.segment_names])
    mesh.colors = palette[main]
    lo = mesh.vertices.min(0)
    hi = mesh.vertices.max(0)
    lo = np.minimum(lo, [lo[0], lo[1], 0.0])
    picture = render_meshes([mesh], view=view, style="textured", width=width, height=height,
                            floor=True, supersample=2, frame_box=(lo, hi))
    buffer = io.BytesIO()
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = write_png(Path(folder) / "p.png", picture.pixels)
        buffer.write(path.read_bytes())
    return buffer.getvalue()


def _picture_html(model: Model, q: np.ndarray, method: str, parts: Mapping[str, float],
                  picture: Picture, caption: str) -> str:
    colours = segment_colours(model, method, parts)
    if picture == "skin":
        png = skin_picture_png(model, q, colours)
        image = (f'<img alt="{html.escape(caption)}" width="320" '
                 f'src="data:image/png;base64,{base64.b64encode(png).decode()}">')
    else:
        image = stick_figure_svg(model, q, colours)
    return f'<figure class="body">{image}<figcaption>{html.escape(caption)}</figcaption></figure>'


# --------------------------------------------------------------------------- time plots
def time_plot_svg(times: np.ndarray, series: MethodSeries) -> str:
    """The score of one method over time on its action-level bands (inline SVG)."""
    plt = _matplotlib()
    label, unit, _ = SCORES[series.name]
    fig, ax = plt.subplots(figsize=(7.2, 2.2), dpi=100)
    bands = _bands(series)
    for lo, hi, colour in bands:
        ax.axhspan(lo, hi, color=colour, alpha=0.18, lw=0)
    if not bands:                       # no score bands (fatigue): shade each frame's level
        edges = np.concatenate([[times[0]], (times[1:] + times[:-1]) / 2, [times[-1]]])
        colour_of = {b.level: b.colour for b in series.levels}
        for k, level in enumerate(series.action_level):
            ax.axvspan(edges[k], edges[k + 1], color=colour_of[int(level)], alpha=0.18, lw=0)
    ax.plot(times, series.score, color="#222222", lw=1.6, marker="o" if len(times) <= 60
            else None, ms=3)
    worst = series.worst_frame
    ax.plot([times[worst]], [series.score[worst]], "o", color="#d23a2c", ms=7, zorder=5)
    values = np.concatenate([series.score, [b for band in bands for b in band[:2]]])
    finite = values[np.isfinite(values)]
    if bands:
        ax.set_ylim(min(finite.min(), bands[0][0]), max(finite.max(), bands[-1][1]))
    ax.set_xlim(times[0], times[-1])
    ax.set_xlabel("time (s)", fontsize=8)
    ax.set_ylabel(f"{label}" + (f" ({unit})" if unit else ""), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, color="#dddddd", lw=0.5)
    fig.tight_layout()
    return _svg(fig)


def hold_plot_svg(history: Any) -> str:
    """Residual capacity and demand (% MVC) of each joint over a held posture (inline SVG)."""
    plt = _matplotlib()
    fig, ax = plt.subplots(figsize=(7.2, 2.4), dpi=100)
    times = np.asarray(history.times)
    capacity = 100 * np.asarray(history.residual_capacity)
    demand = 100 * np.asarray(history.target_load)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, name in enumerate(history.names):
        c = colours[j % len(colours)]
        ax.plot(times, capacity[:, j], color=c, lw=1.6, label=f"{name} capacity")
        ax.plot(times, demand[:, j], color=c, lw=1.0, ls="--", label=f"{name} demand")
    ax.set_xlim(times[0], times[-1])
    ax.set_ylim(0, 102)
    ax.set_xlabel("time held (s)", fontsize=8)
    ax.set_ylabel("% MVC", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, color="#dddddd", lw=0.5)
    ax.legend(fontsize=6, loc="lower left", ncol=2)
    fig.tight_layout()
    return _svg(fig)


def _bands(series: MethodSeries) -> list[tuple[float, float, str]]:
    levels = LEVELS[series.name]
    colours = [b.colour for b in levels]
    if series.name in _BAND_EDGES:
        edges = _BAND_EDGES[series.name]
        return [(edges[k], edges[k + 1], colours[k]) for k in range(len(edges) - 1)]
    if series.name == "l5s1":
        action = float(series.thresholds.get("action_limit_N", 3400.0))
        permissible = float(series.thresholds.get("permissible_limit_N", 6400.0))
        top = max(float(np.nanmax(series.score)) * 1.1, permissible * 1.15)
        return [(0.0, action, colours[0]), (action, permissible, colours[1]),
                (permissible, top, colours[2])]
    if series.name == "strength":
        design = float(series.thresholds.get("design_limit_pct", 99.0))
        upper = float(series.thresholds.get("upper_limit_pct", 25.0))
        return [(0.0, upper, colours[2]), (upper, design, colours[1]),
                (design, 100.0, colours[0])]
    return []


def level_share_html(series: MethodSeries) -> str:
    """A stacked bar of the share of time per action level (plain HTML, no script)."""
    cells = []
    for band in series.levels:
        share = series.time_share()[band.level]
        if share <= 0:
            continue
        cells.append(f'<span style="width:{share * 100:.3f}%;background:{band.colour}" '
                     f'title="level {band.level}: {share * 100:.1f}%">'
                     f'{share * 100:.0f}%</span>' if share >= 0.06 else
                     f'<span style="width:{share * 100:.3f}%;background:{band.colour}" '
                     f'title="level {band.level}: {share * 100:.1f}%"></span>')
    return f'<div class="share">{"".join(cells)}</div>'


# --------------------------------------------------------------------------- tables
def _flatten(data: Any, prefix: str = "") -> list[tuple[str, str]]:
    rows: list[tuple[str, str]] = []
    if isinstance(data, Mapping):
        for key, value in data.items():
            rows += _flatten(value, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(data, (list, tuple)) and len(data) > 12:
        rows.append((prefix, f"[{len(data)} values]"))
    elif isinstance(data, (list, tuple)) and all(not isinstance(v, (Mapping, list, tuple))
                                                 for v in data):
        rows.append((prefix, ", ".join(_fmt(v) for v in data)))
    elif isinstance(data, (list, tuple)):
        for k, value in enumerate(data):
            rows += _flatten(value, f"{prefix}[{k}]")
    else:
        rows.append((prefix, _fmt(data)))
    return rows


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.4g}"
    return str(value)


def _kv_table(rows: list[tuple[str, str]], cls: str = "kv") -> str:
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
                   for k, v in rows)
    return f'<table class="{cls}">{body}</table>'


def _badge(series: MethodSeries, frame: int) -> str:
    level = int(series.action_level[frame])
    band = next(b for b in series.levels if b.level == level)
    return (f'<span class="badge" style="background:{band.colour}">level {band.level}: '
            f'{html.escape(band.label)}</span>')


def _part_table(series: MethodSeries, frame: int) -> str:
    ranges = PART_RANGES.get(series.name, {})
    bases: dict[str, dict[str, float]] = {}
    for part, values in series.part_scores.items():
        side, base = _split_side(part)
        side = side or "both"
        bases.setdefault(base, {})[side] = float(values[frame])
    has_sides = any(("right" in v or "left" in v) for v in bases.values())
    head = "<tr><th>part</th>" + ("<th>right</th><th>left</th>" if has_sides else
                                  "<th>score</th>") + "<th>range</th></tr>"
    rows = []
    for base, by_side in bases.items():
        lo, hi = ranges.get(base, (np.nan, np.nan))

        def cell(v: float | None, lo: float = lo, hi: float = hi) -> str:
            if v is None or not np.isfinite(v):
                return "<td>–</td>"
            fraction = (v - lo) / (hi - lo) if np.isfinite(lo) and hi > lo else 0.0
            return (f'<td class="score" style="background:{_hex(score_colour(fraction))}">'
                    f"{v:g}</td>")

        if has_sides:
            both = by_side.get("both")
            cells = cell(by_side.get("right", both)) + cell(by_side.get("left", both))
        else:
            cells = cell(by_side.get("both"))
        rng = f"{lo:g}–{hi:g}" if np.isfinite(lo) else ""
        rows.append(f"<tr><th>{html.escape(base.replace('_', ' '))}</th>{cells}"
                    f"<td>{rng}</td></tr>")
    return f'<table class="parts">{head}{"".join(rows)}</table>'


def _frame_table(assessment: Assessment, limit: int = 400) -> str:
    names, data = assessment.table()
    keep = [k for k, n in enumerate(names) if n in ("frame", "t_s") or
            n.endswith("_action_level") or "_score" in n]
    rows_idx = np.arange(len(data))
    note = ""
    if len(rows_idx) > limit:
        rows_idx = np.unique(np.linspace(0, len(data) - 1, limit).round().astype(int))
        note = (f"<p class=note>{len(rows_idx)} of {len(data)} frames shown (evenly spaced); "
                f"the CSV and JSON outputs hold every frame.</p>")
    head = "".join(f"<th>{html.escape(names[k])}</th>" for k in keep)
    body = []
    for j in rows_idx:
        cells = []
        for k in keep:
            v = data[j, k]
            cells.append(f"<td>{int(v)}</td>" if float(v).is_integer() and names[k] != "t_s"
                         else f"<td>{v:.4g}</td>")
        body.append(f"<tr>{''.join(cells)}</tr>")
    return (f'{note}<div class="scroll"><table class="frames" id="vt-frames"><thead><tr>{head}'
            f'</tr></thead><tbody>{"".join(body)}</tbody></table></div>')


# --------------------------------------------------------------------------- the page
_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;
 margin:0;color:#222;background:#f6f6f7}
main{max-width:1100px;margin:0 auto;padding:24px 28px 60px;background:#fff}
h1{font-size:1.6em;margin:0 0 4px}h2{font-size:1.25em;border-bottom:2px solid #ddd;
 padding-bottom:4px;margin-top:34px}h3{font-size:1.05em;margin:18px 0 6px}
.sub{color:#666;margin:0 0 16px}
table{border-collapse:collapse;font-size:0.88em;margin:6px 0 12px}
th,td{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f2f2f4;font-weight:600}td.score{text-align:center;font-weight:600;color:#111}
table.summary td,table.summary th{padding:5px 9px}
.badge{display:inline-block;padding:2px 8px;border-radius:10px;color:#111;font-weight:600;
 font-size:0.85em}
.share{display:flex;width:260px;height:18px;border-radius:4px;overflow:hidden;
 border:1px solid #ccc;font-size:11px;line-height:18px}
.share span{display:block;text-align:center;color:#111;overflow:hidden;white-space:nowrap}
.figs{display:flex;flex-wrap:wrap;gap:14px;align-items:flex-start}
figure.body{margin:0;border:1px solid #e2e2e2;border-radius:6px;padding:6px;background:#fff}
figure.body svg{width:330px;height:auto;display:block}
figure.body img{display:block}
.ramp{display:inline-block;width:160px;height:12px;vertical-align:middle;border-radius:3px;
 background:linear-gradient(90deg,#3b9e4a,#e3c21c,#ed8a1f,#d13b2b)}
figcaption{font-size:0.85em;color:#444;text-align:center;margin-top:4px}
.legend span{display:inline-block;padding:1px 8px;margin-right:4px;border-radius:3px;
 font-size:0.8em}
.method{border-left:4px solid #ccc;padding-left:14px;margin:22px 0}
.scroll{max-height:420px;overflow:auto;border:1px solid #eee}
table.frames{font-size:0.78em}table.frames th{position:sticky;top:0}
.note{color:#666;font-size:0.85em}details summary{cursor:pointer;color:#333;font-size:0.9em}
.plot svg{width:100%;max-width:760px;height:auto}
footer{margin-top:40px;color:#888;font-size:0.8em}
@media print{body{background:#fff}main{padding:0}.scroll{max-height:none}}
"""

_METHOD_TITLES = {
    "rula": "RULA — Rapid Upper Limb Assessment (McAtamney & Corlett 1993)",
    "reba": "REBA — Rapid Entire Body Assessment (Hignett & McAtamney 2000)",
    "owas": "OWAS — Ovako Working posture Analysis System (Karhu et al. 1977)",
    "l5s1": "L5/S1 compression and shear (single equivalent muscle; NIOSH 1981 limits)",
    "strength": "Static strength, % capable",
    "fatigue": "Fatigue (three-compartment model, Xia & Frey-Law 2008)",
}


def report_html(assessment: Assessment, *, picture: Picture = "stick",
                title: str | None = None) -> str:
    """The report page (one string of HTML, self-contained)."""
    if picture not in ("skin", "stick", "none"):
        from vitruvian.errors import InputError

        raise InputError(f"picture {picture!r} is not known; expected skin, stick or none.")
    a = assessment
    body = a.model_summary()
    source = str(a.inputs.get("source", ""))
    kind = "motion" if a.is_motion else "posture"
    title = title or f"Ergonomic assessment — {Path(source).name or kind}"
    out = [f"<h1>{html.escape(title)}</h1>"]
    what = (f"a motion of {a.n_frames} frames over {a.inputs.get('duration_s', 0):.3g} s"
            if a.is_motion else "one posture")
    out.append(f'<p class="sub">{html.escape(what)}; '
               f'{html.escape(str(body["sex"]))}, stature {body["stature_m"]:.3f} m, body mass '
               f'{body["body_mass_kg"]:.1f} kg; hand load {a.inputs.get("load_kg", 0):g} kg</p>')
    # ---------------------------------------------------------------- summary
    rows = ["<tr><th>method</th><th>score</th><th>worst</th><th>action level (worst)</th>"
            + ("<th>worst at</th><th>share of time per level</th>" if a.is_motion else "")
            + "</tr>"]
    for name, series in a.methods.items():
        label, unit, _high_is_bad = SCORES[name]
        worst = series.worst_frame
        value = format_score(series.maximum, unit)
        extra = ""
        if a.is_motion:
            extra = (f"<td>{a.times[worst]:.3g} s (frame {worst})</td>"
                     f"<td>{level_share_html(series)}</td>")
        rows.append(f'<tr><th><a href="#m-{name}">{name.upper()}</a></th>'
                    f"<td>{html.escape(label)}</td><td>{html.escape(value)}</td>"
                    f"<td>{_badge(series, worst)}</td>{extra}</tr>")
    out.append('<h2 id="summary">Summary</h2>')
    out.append(f'<table class="summary" id="vt-summary">{"".join(rows)}</table>')
    # ---------------------------------------------------------------- pictures
    observational = [n for n in ("rula", "reba", "owas") if n in a.methods
                     and a.methods[n].part_scores]
    if observational and picture != "none":
        out.append('<h2 id="pictures">Body coloured by part score</h2>')
        out.append('<p class="legend">Colour = the part score\'s place in its range: lowest '
                   '<span class="ramp"></span> highest; grey = not scored by the method. '
                   + ("The first, worst and last frames are shown." if a.is_motion else "")
                   + "</p>")
        for name in observational[:2]:
            series = a.methods[name]
            frames = [series.worst_frame]
            if a.is_motion:
                frames = sorted({0, series.worst_frame, a.n_frames - 1})
            figures = []
            for frame in frames:
                parts = {k: float(v[frame]) for k, v in series.part_scores.items()}
                when = f" at t = {a.times[frame]:.3g} s (frame {frame})" if a.is_motion else ""
                tag = " — worst" if a.is_motion and frame == series.worst_frame else ""
                caption = f"{name.upper()} {series.score[frame]:g}{when}{tag}"
                figures.append(_picture_html(a.model, a.q[frame], name, parts, picture,
                                             caption))
            out.append(f"<h3>{name.upper()} part scores on the body</h3>")
            out.append(f'<div class="figs">{"".join(figures)}</div>')
    # ---------------------------------------------------------------- per method
    for name, series in a.methods.items():
        label, unit, _ = SCORES[name]
        worst = series.worst_frame
        out.append(f'<section class="method" id="m-{name}">')
        out.append(f"<h2>{html.escape(_METHOD_TITLES[name])}</h2>")
        value = format_score(series.maximum, unit)
        when = f" at t = {a.times[worst]:.3g} s (frame {worst})" if a.is_motion else ""
        out.append(f"<p>{html.escape(label)}: <b>{html.escape(value)}</b>{html.escape(when)} "
                   f"{_badge(series, worst)}</p>")
        if series.part_scores:
            out.append(f"<h3>Part scores{html.escape(when)}</h3>")
            out.append(_part_table(series, worst))
        if a.is_motion:
            out.append("<h3>Time history</h3>")
            out.append(f'<div class="plot">{time_plot_svg(a.times, series)}</div>')
            out.append("<h3>Share of time per action level</h3>")
            share = series.time_share()
            out.append(_kv_table([(f"level {b.level}: {b.label}", f"{share[b.level] * 100:.1f} %")
                                  for b in series.levels]))
        elif name == "fatigue" and hasattr(series.results[0], "residual_capacity"):
            out.append("<h3>The held posture over time</h3>")
            out.append(f'<div class="plot">{hold_plot_svg(series.results[0])}</div>')
        out.append("<h3>Action levels</h3>")
        out.append('<p class="legend">' + "".join(
            f'<span style="background:{b.colour}">{b.level}: {html.escape(b.label)}</span>'
            for b in series.levels) + "</p>")
        out.append("<h3>Inputs and thresholds used</h3>")
        out.append(_kv_table(_flatten(series.thresholds) or [("(defaults)", "")]))
        if series.notes:
            out.append("<p class=note>" + html.escape("; ".join(series.notes)) + "</p>")
        out.append("<details><summary>Full result at the worst frame</summary>"
                   + _kv_table(_flatten(_worst_dict(series))) + "</details>")
        out.append("</section>")
    # ---------------------------------------------------------------- frames, inputs
    if a.is_motion:
        out.append('<h2 id="frames">Scores per frame</h2>')
        out.append(_frame_table(a))
    out.append('<h2 id="inputs">Inputs and model</h2>')
    inputs = dict(a.inputs)
    out.append(_kv_table(_flatten({"model": body, "inputs": inputs})))
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    out.append(f"<footer>vitruvian ergonomic assessment, written {stamp}. Scores are computed "
               "from the 3D posture with the angle definitions and thresholds listed above; "
               "observational methods were designed for an observer's judgement.</footer>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title>"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<style>{_CSS}</style></head><body><main>" + "\n".join(out)
            + "</main></body></html>\n")


def _worst_dict(series: MethodSeries) -> Any:
    result = series.results[series.worst_frame]
    from vitruvian.ergonomics.assess import _result_dict

    return _result_dict(result)


def write_report(assessment: Assessment, path: str | Path, *, picture: Picture = "stick",
                 title: str | None = None) -> Path:
    """Write the report to ``path`` atomically (the page is built before the file opens)."""
    from vitruvian.io.atomic import write_text_atomic

    text = report_html(assessment, picture=picture, title=title)
    return write_text_atomic(path, text)


__all__ = ["PART_RANGES", "hold_plot_svg", "level_share_html", "report_html", "score_colour",
           "segment_colours", "skin_picture_png", "stick_figure_svg", "time_plot_svg",
           "write_report"]

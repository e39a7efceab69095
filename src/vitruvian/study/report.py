"""The study's one self-contained HTML report: shares per task, who cannot, the worst cases.

Pictures are stick figures of the predicted postures (:func:`vitruvian.posture.picture.
draw_posture`) with the task's targets and obstacles, written to ``pictures/`` and embedded
in the page as base64 PNG, so the page needs no other file. Nothing in the page depends on
the time or the machine, so a resumed run writes the same bytes as an uninterrupted one.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:24px;
color:#1d232b;max-width:1200px}
h1{font-size:24px;margin:0 0 4px}h2{font-size:19px;margin:28px 0 8px;border-bottom:1px solid
#d5dbe3;padding-bottom:4px}h3{font-size:15px;margin:14px 0 6px}
p.lead{color:#4a5563;margin:0 0 14px}
table{border-collapse:collapse;font-size:13px;margin:6px 0 12px}
th,td{border:1px solid #d5dbe3;padding:4px 8px;text-align:right}
th{background:#eef2f6}td.l,th.l{text-align:left}
.bar{background:#e6eaef;width:120px;height:12px;display:inline-block;vertical-align:middle;
position:relative}td.l{white-space:nowrap}.bar span{position:absolute;left:0;top:0;height:12px}
.ok{background:#3a8f5c}.comf{background:#2f6fb3}
.bad{color:#a12a2a}.good{color:#2a7a45}.muted{color:#6b7583}
.cases{display:flex;flex-wrap:wrap;gap:12px}.case{border:1px solid #d5dbe3;padding:6px;
width:360px;font-size:12px}.case img{width:100%}
"""


def _bar(share: float, cls: str) -> str:
    return (f'<span class="bar"><span class="{cls}" style="width:{100 * share:.1f}%">'
            f'</span></span> {share:.0%}')


def _picture(study: Any, task: Any, record: Mapping[str, Any], path: Path) -> Path:
    from vitruvian.io.atomic import atomic_path
    from vitruvian.io.taskfile import TaskSpec, validate
    from vitruvian.posture.picture import draw_posture
    from vitruvian.posture.taskfile import build_obstacles
    from vitruvian.study.family import Manikin
    from vitruvian.tasks.mesh import mesh_from_dict

    fields = dict(record["manikin"])
    manikin = Manikin(**fields)
    model = manikin.model()
    targets = {str(t.get("key") or t["point"]): tuple(t["position"])
               for t in task.data.get("targets", [])}
    if task.see is not None:
        targets.update({name: tuple(p) for name, p in task.see["targets"].items()
                        if max(abs(c) for c in p) < 3.0})      # far targets would shrink it
    spec = validate(TaskSpec, {k: v for k, v in task.data.items()
                               if k in ("obstacles",)}, f"task {task.name!r}")
    obstacles = build_obstacles(spec.obstacles, task.base, f"task {task.name!r}")
    if task.see is not None:
        obstacles += [mesh_from_dict(o) for o in task.see["occluders"]]
    verdict = "cannot" if not record["feasible"] else (
        "comfortable" if record["comfortable"] else "uncomfortable")
    with atomic_path(path) as tmp:
        draw_posture(model, np.asarray(record["q"]), tmp, targets=targets, obstacles=obstacles,
                     view="iso", title=f"{task.name}: {manikin.name} ({verdict})")
    return path


def write_report(study: Any, records: Mapping[tuple[str, str], Mapping[str, Any]],
                 summary: Mapping[str, Any], out: Path, *, pictures: int = 3) -> Path:
    """Write ``out/report.html`` (and ``out/pictures/*.png``); returns the report's path."""
    from vitruvian.io.atomic import write_text_atomic

    s = study.settings
    comfort = [f"discomfort ≤ {s.discomfort_max:g}" if s.discomfort_max is not None else "",
               f"RULA ≤ {s.rula_max}" if s.rula_max is not None else "",
               f"REBA ≤ {s.reba_max}" if s.reba_max is not None else ""]
    comfort_text = " and ".join(c for c in comfort if c) or "feasible"
    family = study.family
    kinds: dict[str, int] = {}
    for m in family:
        kinds[m.kind] = kinds.get(m.kind, 0) + 1
    parts = [f"<!doctype html><html><head><meta charset='utf-8'>"
             f"<title>{html.escape(study.spec.name)}: who fits</title><style>{_CSS}</style>"
             f"</head><body>",
             f"<h1>{html.escape(study.spec.name)}</h1>",
             f"<p class='lead'>{html.escape(study.spec.description)} "
             f"{len(family)} manikins ("
             + ", ".join(f"{v} {k}" for k, v in sorted(kinds.items())) +
             f") × {len(study.tasks)} tasks. A manikin <b>can do</b> a task when its posture "
             f"problem converges (every target reached, every obstacle cleared) and, in a "
             f"sight-line task, it sees every target past the environment; it does it "
             f"<b>comfortably</b> when, in addition, {html.escape(comfort_text)} "
             f"(discomfort of the task's moving joints, Yang et al. 2004; RULA, McAtamney &amp; "
             f"Corlett 1993; REBA, Hignett &amp; McAtamney 2000).</p>",
             "<h2>Summary</h2><table><tr><th class='l'>task</th><th class='l'>kind</th>"
             "<th>manikins</th><th class='l'>can do</th><th class='l'>comfortably</th>"
             "<th class='l'>women can / comfortably</th><th class='l'>men can / comfortably"
             "</th></tr>"]
    for t in summary["tasks"]:
        cells = []
        for sex in ("female", "male"):
            b = t["by_sex"].get(sex)
            cells.append("–" if b is None else
                         f"{b['feasible']}/{b['manikins']} · {b['comfortable']}/{b['manikins']}")
        parts.append(f"<tr><td class='l'>{html.escape(t['task'])}</td><td class='l'>{t['kind']}"
                     f"</td><td>{t['manikins']}</td>"
                     f"<td class='l'>{_bar(t['feasible_share'], 'ok')} ({t['feasible']})</td>"
                     f"<td class='l'>{_bar(t['comfortable_share'], 'comf')} "
                     f"({t['comfortable']})</td>"
                     f"<td class='l'>{cells[0]}</td><td class='l'>{cells[1]}</td></tr>")
    parts.append("</table>")
    pic_dir = out / "pictures"
    for task, t in zip(study.tasks, summary["tasks"], strict=True):
        parts.append(f"<h2>{html.escape(task.name)}</h2><p class='muted'>{task.kind} task "
                     f"file {html.escape(task.path.name)}</p>")
        cannot = t["infeasible_manikins"]
        uneasy = t["uncomfortable_manikins"]
        parts.append(f"<p><b>Cannot do it ({len(cannot)}):</b> "
                     + (", ".join(html.escape(n) for n in cannot) or "none") + "</p>")
        parts.append(f"<p><b>Can, but not comfortably ({len(uneasy)}):</b> "
                     + (", ".join(html.escape(n) for n in uneasy) or "none") + "</p>")
        parts.append(_scatter(study, task, records))
        worst = t["worst"][:pictures]
        if worst:
            parts.append("<h3>Worst cases</h3><div class='cases'>")
            for name in worst:
                record = records[(task.name, name)]
                path = _picture(study, task, record, pic_dir / f"{task.slug}__{name}.png")
                data = base64.b64encode(path.read_bytes()).decode("ascii")
                why = "; ".join(record["reasons"]) or "comfortable: " + ", ".join(
                    [f"discomfort {record['measures']['discomfort']:.3g}"]
                    * ("discomfort" in record["measures"])
                    + [f"{k.upper()} {v['score']:g}" for k, v in record["scores"].items()])
                parts.append(f"<div class='case'><img alt='{html.escape(name)}' "
                             f"src='data:image/png;base64,{data}'><br><b>{html.escape(name)}"
                             f"</b>: {html.escape(why)}</div>")
            parts.append("</div>")
        parts.append(_manikin_table(study, task, records))
    parts.append("<h2>How the manikins were made</h2><p class='muted'>Percentile manikins: "
                 "stature and mass at the ANSUR II percentile (Gordon et al. 2014), every "
                 "length from stature (de Leva 1996). Sampled and boundary manikins: stature, "
                 "sitting height, arm length (acromion to wrist) and mass from the ANSUR II "
                 "means, SDs and correlations; boundary manikins lie on the accommodation "
                 "hyper-ellipsoid along its principal axes (Meindl et al. 1993; Bittner 2000). "
                 "Sitting height sets the legs and trunk, arm length the upper arm and forearm "
                 "(see vitruvian.study.family).</p></body></html>")
    path = out / "report.html"
    write_text_atomic(path, "\n".join(parts) + "\n")
    return path


_COLOURS = {"cannot": "#c0392b", "uncomfortable": "#e69b22", "comfortable": "#2f8f55"}


def _verdict(record: Mapping[str, Any]) -> str:
    return "cannot" if not record["feasible"] else (
        "comfortable" if record["comfortable"] else "uncomfortable")


def _scatter(study: Any, task: Any, records: Mapping[tuple[str, str], Any]) -> str:
    """Stature against sitting height of every manikin, coloured by the verdict (inline SVG)."""
    values = np.array([m.values() for m in study.family])
    width, height, pad = 420, 300, 46
    lo, hi = values[:, :2].min(axis=0), values[:, :2].max(axis=0)
    span = np.where(hi - lo > 1e-9, hi - lo, 1.0)
    lo, span = lo - 0.06 * span, span * 1.12

    def xy(v: np.ndarray) -> tuple[float, float]:
        return (pad + (v[0] - lo[0]) / span[0] * (width - pad - 10),
                height - pad - (v[1] - lo[1]) / span[1] * (height - pad - 10))

    out = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
           f"style='font-size:11px;font-family:inherit'>",
           f"<rect x='{pad}' y='10' width='{width - pad - 10}' height='{height - pad - 10}' "
           f"fill='#f7f9fb' stroke='#c9d1db'/>"]
    for k in range(5):
        sx = lo[0] + span[0] * (0.1 + 0.2 * k)
        sy = lo[1] + span[1] * (0.1 + 0.2 * k)
        px, _ = xy(np.array([sx, lo[1]]))
        _, py = xy(np.array([lo[0], sy]))
        out.append(f"<text x='{px:.1f}' y='{height - pad + 14}' text-anchor='middle'>"
                   f"{sx * 1000:.0f}</text>")
        out.append(f"<text x='{pad - 4}' y='{py + 4:.1f}' text-anchor='end'>{sy * 1000:.0f}"
                   f"</text>")
    out.append(f"<text x='{(width + pad) / 2}' y='{height - 8}' text-anchor='middle'>stature "
               f"(mm)</text><text x='12' y='{(height - pad) / 2}' text-anchor='middle' "
               f"transform='rotate(-90 12 {(height - pad) / 2})'>sitting height (mm)</text>")
    for m, v in zip(study.family, values, strict=True):
        verdict = _verdict(records[(task.name, m.name)])
        px, py = xy(v)
        shape = (f"<circle cx='{px:.1f}' cy='{py:.1f}' r='4.5'" if m.sex == "female" else
                 f"<rect x='{px - 4:.1f}' y='{py - 4:.1f}' width='8' height='8'")
        out.append(f"{shape} fill='{_COLOURS[verdict]}' fill-opacity='0.85' stroke='#333' "
                   f"stroke-width='0.5'><title>{html.escape(m.name)}: {verdict}</title>"
                   f"{'</circle>' if m.sex == 'female' else '</rect>'}")
    out.append("</svg>")
    legend = " ".join(f"<span style='color:{c}'>&#9679;</span> {k}" for k, c in _COLOURS.items())
    return (f"<div><h3>Who fits</h3>{''.join(out)}<br><span class='muted'>{legend} · circles "
            f"women, squares men</span></div>")


def _status(record: Mapping[str, Any]) -> str:
    hidden = [n for n, line in record.get("sight_lines", {}).items() if not line["seen"]]
    return record["status"] + (f"; not seen: {html.escape(', '.join(hidden))}" if hidden
                               else "")


def _manikin_table(study: Any, task: Any, records: Mapping[tuple[str, str], Any]) -> str:
    s = study.settings
    head = ("<details><summary>Every manikin</summary><table><tr><th class='l'>manikin</th>"
            "<th>stature (m)</th><th>sitting h. (m)</th><th>arm (m)</th><th>mass (kg)</th>"
            "<th class='l'>status</th>" + "".join(f"<th>{m}</th>" for m in s.measures)
            + "".join(f"<th>{k.upper()}</th>" for k in s.scores) + "<th class='l'>verdict</th>"
            "</tr>")
    rows = [head]
    for m in study.family:
        r = records[(task.name, m.name)]
        v = m.values()
        verdict = ("<span class='bad'>cannot</span>" if not r["feasible"] else
                   "<span class='good'>comfortable</span>" if r["comfortable"] else
                   "<span class='bad'>uncomfortable</span>")
        rows.append(
            f"<tr><td class='l'>{html.escape(m.name)}</td><td>{v[0]:.3f}</td><td>{v[1]:.3f}"
            f"</td><td>{v[2]:.3f}</td><td>{v[3]:.1f}</td><td class='l'>{_status(r)}</td>"
            + "".join(f"<td>{r['measures'][k]:.4g}</td>" for k in s.measures)
            + "".join(f"<td>{r['scores'][k]['score']:g}</td>" if k in r["scores"] else
                      "<td>–</td>" for k in s.scores)
            + f"<td class='l'>{verdict}</td></tr>")
    rows.append("</table></details>")
    return "".join(rows)

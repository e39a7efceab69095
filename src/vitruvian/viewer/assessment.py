"""The *Ergonomics* tab: live RULA, REBA and L5/S1 compression while hot points are dragged,
and the body coloured by RULA or REBA part score.

Scoring one posture takes ~10 ms, so it never runs on the IK worker: a layer
(:class:`ScoreLayer`, added with :meth:`ViewerApp.add_layer`) only records each new posture;
the avatar keeps the region colours the tab gave it (``BodyView.set_region_colours``) when it
is re-posed; a scorer thread scores the
latest posture, at most :data:`MAX_RATE` times a second and only when the posture (or the
load) changed, then updates the numbers and the colours.
"""

from __future__ import annotations

import html
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from vitruvian.errors import VitruvianError
from vitruvian.model import Model

if TYPE_CHECKING:  # pragma: no cover
    from vitruvian.viewer.controls import LayerHost

MAX_RATE = 8.0                      # scorings per second at most
COLOUR_MODES = ("off (discomfort)", "RULA part scores", "REBA part scores")
_BASE_WEIGHT = 0.3                  # share of the skin colour kept under the score colour


@dataclass(frozen=True)
class LiveScores:
    """The numbers the tab shows for one posture.

    Attributes:
        rula, reba: Grand scores; ``rula_level``, ``reba_level`` their action levels.
        compression_N: L5/S1 compression [N]; ``l5s1_level`` 1 below the 3400 N NIOSH
            action limit, 2 up to 6400 N, 3 above.
        rula_parts, reba_parts: Part scores (for the body colours).
        load_kg: Hand load used [kg].
        seconds: Time the scoring took [s].
    """

    rula: int
    rula_level: int
    reba: int
    reba_level: int
    compression_N: float
    l5s1_level: int
    rula_parts: Mapping[str, int]
    reba_parts: Mapping[str, int]
    load_kg: float
    seconds: float


def live_scores(model: Model, q: np.ndarray, *, load_kg: float = 0.0) -> LiveScores:
    """RULA, REBA and L5/S1 compression of one posture (the angles are measured once)."""
    from vitruvian.ergonomics.angles import posture_angles
    from vitruvian.ergonomics.l5s1 import l5s1_load
    from vitruvian.ergonomics.reba import reba_from_angles
    from vitruvian.ergonomics.rula import rula_from_angles

    started = time.perf_counter()
    q = np.clip(np.asarray(q, dtype=float), model.lower, model.upper)
    angles = posture_angles(model, q)
    r = rula_from_angles(angles, load_kg=load_kg)
    b = reba_from_angles(angles, load_kg=load_kg)
    # Zero velocities and accelerations take the numpy inverse dynamics (the same static
    # torques): this runs on the tab's own thread, and numpy code is safe beside the compiled
    # and CasADi functions the viewer's other threads call.
    rest = np.zeros_like(q)
    l5 = l5s1_load(model, q, dq=rest, ddq=rest, hand_load_kg=load_kg)
    compression = float(l5.compression_N)
    action = float(getattr(l5, "action_limit_N", 3400.0))
    maximum = float(getattr(l5, "maximum_limit_N", 6400.0))
    level = 1 if compression < action else 2 if compression < maximum else 3
    return LiveScores(int(r.score), int(r.action_level), int(b.score), int(b.action_level),
                      compression, level, dict(r.part_scores), dict(b.part_scores),
                      float(load_kg), time.perf_counter() - started)


def region_colours(model: Model, method: str, parts: Mapping[str, float],
                   base_rgb: tuple[int, int, int]) -> dict[str, tuple[int, int, int]]:
    """The colour (0–255) of each avatar region (segments; fingers join their hand) from a
    method's part scores: the report's green → red ramp over a light share of the skin."""
    from vitruvian.ergonomics.report import segment_colours
    from vitruvian.viewer.body import region_of_segments

    colours = segment_colours(model, method, parts)
    base = np.array(base_rgb, dtype=float)
    out: dict[str, tuple[int, int, int]] = {}
    for segment, region in region_of_segments(model).items():
        rgb = colours.get(region) or colours.get(segment)
        if rgb is None:
            continue
        mixed = _BASE_WEIGHT * base + (1 - _BASE_WEIGHT) * 255.0 * np.array(rgb)
        out[region] = tuple(int(np.rint(x)) for x in mixed)   # type: ignore[assignment]
    return out


def scores_html(scores: LiveScores | None, note: str = "") -> str:
    """The tab's numbers as HTML (ids ``vt-ergo-*`` for tests and pages)."""
    from vitruvian.ergonomics.assess import LEVELS

    if scores is None:
        return f'<div id="vt-ergo" data-state="waiting" style="font-size:0.85em">' \
               f'{html.escape(note or "waiting for a posture…")}</div>'

    def row(label: str, key: str, value: str, method: str, level: int) -> str:
        band = next((b for b in LEVELS[method] if b.level == level), LEVELS[method][-1])
        return (f"<tr><td>{label}</td><td style='text-align:right;font-weight:600' "
                f"id='vt-ergo-{key}'>{value}</td><td><span style='background:{band.colour};"
                f"padding:0 6px;border-radius:8px;font-size:0.9em' id='vt-ergo-{key}-level' "
                f"data-level='{level}'>{html.escape(band.label)}</span></td></tr>")

    rows = [row("RULA", "rula", str(scores.rula), "rula", scores.rula_level),
            row("REBA", "reba", str(scores.reba), "reba", scores.reba_level),
            row("L5/S1", "l5s1", f"{scores.compression_N:.0f} N", "l5s1", scores.l5s1_level)]
    foot = (f"<div style='color:#888;font-size:0.85em'>hand load {scores.load_kg:g} kg · "
            f"scored in {scores.seconds * 1000:.0f} ms{' · ' + html.escape(note) if note else ''}"
            "</div>")
    return (f'<div id="vt-ergo" data-state="scored" data-rula="{scores.rula}" '
            f'data-reba="{scores.reba}" data-l5s1="{scores.compression_N:.1f}" '
            f'style="font-size:0.85em"><table style="width:100%">{"".join(rows)}</table>'
            f"{foot}</div>")


class ScoreLayer:
    """A viewer layer that hands each new posture to the scorer (and, if given, calls
    ``apply_colours`` after the avatar was re-posed; the tab needs none, since the avatar
    keeps the region colours it was given)."""

    def __init__(self, on_posture: Callable[[np.ndarray], None],
                 apply_colours: Callable[[], None] | None = None) -> None:
        self._on_posture = on_posture
        self._apply: Callable[[], None] = apply_colours or (lambda: None)

    def update(self, model: Model, q: np.ndarray) -> None:
        self._on_posture(np.asarray(q, dtype=float))
        self._apply()

    def remove(self) -> None:
        self._on_posture = lambda q: None
        self._apply = lambda: None


class AssessmentTab:
    """The *Ergonomics* tab of the control panel (see the module docstring)."""

    def __init__(self, app: LayerHost, tab: Any, guard: Any) -> None:
        self.app, self.tab, self._guard = app, tab, guard
        gui = app.server.gui
        self.scores: LiveScores | None = None
        self.scorings = 0
        self._lock = threading.Lock()
        self._score_lock = threading.Lock()
        self._wake = threading.Event()
        self._latest: np.ndarray | None = None
        self._scored_key: tuple[bytes, float] | None = None
        self._colours: dict[str, tuple[int, int, int]] = {}
        self._closed = False
        with tab:
            self.live = gui.add_html(scores_html(None))
            self.load = gui.add_number("Hand load (kg)", initial_value=0.0, min=0.0, max=100.0,
                                       step=0.5, hint="Mass held in the hands, shared by "
                                                      "both palms (RULA/REBA force, L5/S1).")
            self.colour = gui.add_dropdown("Colour the body by", options=list(COLOUR_MODES),
                                           initial_value=COLOUR_MODES[0])
            gui.add_markdown("RULA (McAtamney & Corlett 1993), REBA (Hignett & McAtamney "
                             "2000), L5/S1 compression against the NIOSH limits (3400 N, "
                             "6400 N). Full report: `vitruvian assess FILE --html R.html`.")
        self.load.on_update(lambda event: self._wake.set())
        self.colour.on_update(lambda event: self._colour_changed())
        app.add_layer("ergonomics", ScoreLayer(self._posture_changed))
        self._thread = threading.Thread(target=self._loop, name="vitruvian-ergonomics",
                                        daemon=True)
        self._thread.start()

    # ---------------------------------------------------------------- posture flow
    def _posture_changed(self, q: np.ndarray) -> None:
        with self._lock:
            self._latest = q
        self._wake.set()

    def _loop(self) -> None:
        while not self._closed and not self.app.closing:
            if not self._wake.wait(timeout=0.5):
                continue
            self._wake.clear()
            started = time.perf_counter()
            try:
                self.score_now()
            except (VitruvianError, ValueError) as err:
                self.live.content = scores_html(None, f"cannot score this posture: {err}")
            rest = 1.0 / MAX_RATE - (time.perf_counter() - started)
            if rest > 0:
                time.sleep(rest)

    def score_now(self) -> LiveScores | None:
        """Score the latest posture if it (or the load) changed; update numbers and colours.
        Safe to call from any thread (calls run one at a time)."""
        with self._score_lock:
            return self._score_now()

    def _score_now(self) -> LiveScores | None:
        with self._lock:
            q = self._latest
        if q is None:
            q = np.asarray(self.app.shown_q, dtype=float)
        load = max(float(self.load.value or 0.0), 0.0)
        key = (np.round(q, 9).tobytes(), load)
        if key == self._scored_key and self.scores is not None:
            return self.scores
        scores = live_scores(self.app.model, q, load_kg=load)
        self.scores, self._scored_key = scores, key
        self.scorings += 1
        self.live.content = scores_html(scores)
        self._update_colours()
        return scores

    # ---------------------------------------------------------------- colours
    def _colour_changed(self) -> None:
        self._update_colours()

    def _update_colours(self) -> None:
        scores, mode = self.scores, self.colour.value
        if scores is None or mode == COLOUR_MODES[0]:
            if self._colours:                 # back to the avatar's own colours
                self._colours = {}
                self.app.body.set_region_colours({})
            return
        method = "rula" if mode.startswith("RULA") else "reba"
        parts = scores.rula_parts if method == "rula" else scores.reba_parts
        self._colours = region_colours(self.app.model, method, parts, self.app.body.base_rgb())
        self.apply_colours()

    def apply_colours(self) -> None:
        """Colour the avatar's regions by the current part scores (when colouring is on)."""
        if self._colours:
            self.app.body.set_region_colours(self._colours)

    def region_colour(self, region: str) -> tuple[int, int, int] | None:
        """The colour given to an avatar region (None: the avatar's own)."""
        return self._colours.get(region)

    def close(self) -> None:
        self._closed = True
        self._wake.set()
        self.app.remove_layer("ergonomics")


__all__ = [
    "COLOUR_MODES",
    "AssessmentTab",
    "LiveScores",
    "ScoreLayer",
    "live_scores",
    "region_colours",
    "scores_html",
]

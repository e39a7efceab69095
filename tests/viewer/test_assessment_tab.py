"""The Ergonomics tab: live RULA/REBA/L5-S1 numbers that follow the posture (scored off the
IK thread, only when the posture changes) and the body coloured by part score; then the same
in the browser with the session viewer."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

pytest.importorskip("viser", reason="the viewer needs viser (vitruvian[viewer])")

import vitruvian as vt  # noqa: E402
from vitruvian.ergonomics.l5s1 import l5s1_load  # noqa: E402
from vitruvian.ergonomics.reba import reba  # noqa: E402
from vitruvian.ergonomics.rula import rula  # noqa: E402
from vitruvian.viewer.assessment import (  # noqa: E402
    COLOUR_MODES,
    AssessmentTab,
    live_scores,
    region_colours,
)
from vitruvian.viewer.body import SKIN_RGB, BodyView, capsule_body  # noqa: E402


class _Stage:
    """What the tab uses of a ViewerApp (``viewer.controls.LayerHost``): its server, model,
    avatar, posture and layers (a real viser server and avatar; no IK session)."""

    def __init__(self, model):
        import viser

        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.model = model
        self.shown_q = np.array(model.neutral)
        self.body = BodyView(self.server, model, self.shown_q, mesh=capsule_body(model))
        self.layers = {}
        self.closing = False

    def add_layer(self, name, layer):
        self.layers[name] = layer
        layer.update(self.model, self.shown_q)

    def remove_layer(self, name):
        self.layers.pop(name).remove()

    def pose(self, q):                         # as ViewerApp._publish: avatar, then layers
        self.shown_q = np.asarray(q, float)
        self.body.update(self.shown_q)
        for layer in list(self.layers.values()):
            layer.update(self.model, self.shown_q)

    def close(self):
        self.closing = True
        self.server.stop()


@pytest.fixture(scope="module")
def model():
    return vt.Model.from_anthropometry()


@pytest.fixture
def stage(model):
    s = _Stage(model)
    yield s
    s.close()


def _raised(model, degrees):
    q = np.array(model.neutral)
    q[model.dof_index("right_shoulder_flexion")] = math.radians(degrees)
    return q


def _wait(predicate, timeout=20.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return False


def test_live_scores_equal_the_assessment_functions(model):
    q = _raised(model, 100.0)
    scores = live_scores(model, q, load_kg=6.0)
    assert scores.rula == rula(model, q, load_kg=6.0).score
    assert scores.reba == reba(model, q, load_kg=6.0).score
    assert scores.compression_N == pytest.approx(
        float(l5s1_load(model, q, hand_load_kg=6.0).compression_N))
    assert scores.rula_parts["upper_arm_right"] == 4


def test_part_score_colours_go_from_green_to_red(model):
    colours = region_colours(model, "rula", {"upper_arm_right": 6, "upper_arm_left": 1},
                             SKIN_RGB)
    red, green = colours["right_upper_arm"], colours["left_upper_arm"]
    assert red[0] > red[1] and green[1] > green[0]
    assert "right_thigh" not in colours              # not scored: the avatar's own colour


def test_the_tab_follows_the_posture_and_scores_only_on_change(stage, model):
    tab = AssessmentTab(stage, stage.server.gui.add_folder("Ergonomics"), guard=lambda f: f)
    try:
        assert _wait(lambda: tab.scores is not None)
        assert tab.scores.rula == rula(model, model.neutral).score
        assert 'id="vt-ergo"' in tab.live.content
        count = tab.scorings
        for _ in range(5):                           # the same posture again and again
            stage.pose(model.neutral)
        time.sleep(0.5)
        assert tab.scorings == count
        stage.pose(_raised(model, 100.0))            # a dragged arm
        assert _wait(lambda: tab.scores.rula_parts["upper_arm_right"] == 4)
        assert f'data-rula="{tab.scores.rula}"' in tab.live.content
        tab.load.value = 12.0                        # a heavier load rescored, same posture
        assert _wait(lambda: tab.scores.load_kg == 12.0)
        assert tab.scores.compression_N > live_scores(model, stage.shown_q).compression_N
        tab.colour.value = COLOUR_MODES[1]
        tab._colour_changed()
        colour = tab.region_colour("right_upper_arm")
        assert colour is not None and colour[0] > colour[1]       # upper arm 4+ of 6: warm
        assert stage.body.region_colour("right_upper_arm") == colour
        stage.pose(stage.shown_q)                    # the avatar re-poses: colours stay
        assert stage.body.region_colour("right_upper_arm") == colour
        tab.colour.value = COLOUR_MODES[0]
        tab._colour_changed()
        assert tab.region_colour("right_upper_arm") is None
        assert stage.body.region_colour("right_upper_arm") != colour    # its own again
    finally:
        tab.close()


@pytest.mark.slow
def test_in_the_browser_the_numbers_change_as_a_hot_point_is_dragged(app, browser):
    from .conftest import SHOTS, Tab
    from .test_browser import the_client

    before = set(app.server.get_clients())
    tab = Tab(browser.new_page(), app.url).open()
    key, original = next(iter(app.session.targets.items()))
    original = tuple(original)
    try:
        the_client(app, before)
        tab.page.get_by_role("tab", name="Ergonomics").click()
        tab.page.wait_for_selector("#vt-ergo[data-state=scored]", timeout=30_000)
        ergo = app.panel.ergonomics
        first = ergo.scores
        where = np.array(original) + (0.0, 0.0, 0.35)                   # reach higher
        app.set_hot_point(key, where)
        app.wait_idle()
        assert _wait(lambda: ergo.scores.compression_N != first.compression_N)
        expected = f"{ergo.scores.compression_N:.1f}"
        assert _wait(lambda: tab.page.locator("#vt-ergo").get_attribute("data-l5s1")
                     == expected), "the page did not show the new L5/S1 compression"
        ergo.colour.value = COLOUR_MODES[1]          # colour the avatar by RULA part score
        ergo._colour_changed()
        upper = ergo.region_colour("right_upper_arm")
        assert upper is not None
        assert app.body.region_colour("right_upper_arm") == upper
        time.sleep(1.5)                              # let the WebGL frame settle
        SHOTS.mkdir(parents=True, exist_ok=True)
        tab.page.screenshot(path=str(SHOTS / "ergonomics-tab.png"))
        assert not tab.external and not tab.errors
    finally:
        app.panel.ergonomics.colour.value = COLOUR_MODES[0]   # the session app is shared
        app.panel.ergonomics._colour_changed()
        app.set_hot_point(key, original)                      # back where it was
        app.wait_idle()
        tab.page.close()

"""End-to-end, in chromium: the reach envelope, the zone volume with its sliding cut planes
and motion playback with the live torque plot (server state checked, plus a screenshot)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from PIL import Image

from vitruvian.kinematics import landmark_positions

from .conftest import SHOTS, Tab
from .test_browser import home, skin_fraction, the_client, wait_for

KEY = "right_index_tip"


def by_id(tab: Tab, handle):
    """The page element of a GUI handle (viser gives inputs their uuid as id)."""
    return tab.page.locator(f'[id="{handle._impl.uuid}"]')


def labelled_input(tab: Tab, label: str):
    row = tab.page.get_by_text(label, exact=True).first.locator(
        "xpath=ancestor::*[.//input][1]")
    return row.locator("input").first


def choose(tab: Tab, handle, option: str) -> None:
    by_id(tab, handle).click()
    tab.page.get_by_role("option", name=option, exact=True).click()


@pytest.fixture(scope="module")
def page(app, browser):
    """One page for this module's tests (opening a page costs seconds of software WebGL)."""
    before = set(app.server.get_clients())
    tab = Tab(browser.new_page(), app.url).open()
    client = the_client(app, before)
    yield tab, client
    tab.page.close()


def open_tab(page, name: str) -> tuple[Tab, object]:
    """Show panel tab ``name``; the camera back where the viewer puts it."""
    tab, client = page
    tab.errors.clear()
    client.camera.position = (1.75, -1.55, 1.55)
    client.camera.look_at = (0.35, -0.05, 0.85)
    tab.page.get_by_role("tab", name=name).click()
    return tab, client


def error_text(tab: Tab) -> str:
    box = tab.page.locator("#vt-error")
    return box.first.inner_text() if box.count() else ""


def shot(tab: Tab, name: str) -> np.ndarray:
    SHOTS.mkdir(parents=True, exist_ok=True)
    path = SHOTS / name
    tab.page.screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB"), float)


def blue_fraction(rgb: np.ndarray) -> float:
    """Pixels tinted by the translucent envelope (blue well above red) in the 3D view."""
    view = rgb[:, : int(rgb.shape[1] * 0.7)]
    return float(np.mean((view[..., 2] - view[..., 0] > 25) & (view[..., 2] > 150)))


def grey_fraction(rgb: np.ndarray) -> float:
    """Neutral mid-grey pixels (zone voxels) in the 3D view (the floor is bluish grey)."""
    view = rgb[:, : int(rgb.shape[1] * 0.7)]
    r, g, b = view[..., 0], view[..., 1], view[..., 2]
    return float(np.mean((np.abs(r - g) < 6) & (np.abs(g - b) < 6) & (r > 30) & (r < 225)))


def test_the_reach_envelope_appears_follows_the_chain_choice_and_goes(app, page):
    home(app)
    tab, _ = open_tab(page, "Workspace")
    try:
        time.sleep(1.0)
        before = blue_fraction(shot(tab, "envelope-off.png"))
        by_id(tab, app.panel.workspace.envelope).check()
        wait_for(lambda: app.envelope is not None, what="envelope layer")
        assert app.envelope.wait(120), app.envelope.status
        wait_for(lambda: tab.page.locator("#vt-envelope-status[data-state=ready]").count(),
                 what="envelope status in the page")
        layer = app.envelope
        assert layer.handle is not None and "reach_envelope" in app.layers
        assert layer.chain == "spine,right_arm"
        tip = landmark_positions(app.model, app.session.q)[KEY]
        assert layer.envelope.contains([tip])[0], "the fingertip lies outside its envelope"
        assert not layer.envelope.contains([tip + (2.0, 0, 0)])[0]
        time.sleep(2.0)
        after = blue_fraction(shot(tab, "envelope.png"))
        assert after > before + 0.05, f"no translucent surface on screen ({before}→{after})"
        right = layer.token, layer.vertices[:, 1].mean()
        choose(tab, app.panel.workspace.chain, "left arm + spine")
        wait_for(lambda: layer.chain == "spine,left_arm", what="left chain")
        assert layer.wait(120)
        assert layer.token != right[0] and layer.vertices[:, 1].mean() > right[1] + 0.2
        by_id(tab, app.panel.workspace.envelope).uncheck()
        wait_for(lambda: app.envelope is None, what="envelope removed")
        assert "reach_envelope" not in app.layers and layer.handle is None
        assert tab.errors == []
    finally:
        app.hide_envelope()


def quads_match_slice(layer, plane: str) -> None:
    rgba = layer.slice_rgba(plane)
    s = layer.texels
    assert layer.quads[plane], (f"no {plane} quads: index {layer.index}, shown {layer.shown}, "
                                f"visible {layer.visible}, "
                                f"reached {layer.slice_gray(plane)[1].sum()}")
    axis = {"xy": 2, "xz": 1, "yz": 0}[plane]
    for handle, (r0, r1, c0, c1) in layer.quads[plane]:
        assert handle.position[axis] == pytest.approx(layer.cut(plane))
        np.testing.assert_array_equal(np.asarray(handle.image)[::s, ::s], rgba[r0:r1, c0:c1])


def test_zones_load_from_the_page_and_the_cut_planes_slide(app, page, zones_dir):
    from vitruvian.workspace import load_zones

    home(app)
    tab, client = open_tab(page, "Workspace")
    try:
        client.camera.position = (2.6, -2.5, 2.1)
        client.camera.look_at = (0.55, -0.15, 1.0)
        time.sleep(1.0)
        before = grey_fraction(shot(tab, "zones-off.png"))
        field = labelled_input(tab, "Zones folder")
        field.fill(str(zones_dir))
        field.press("Enter")
        tab.page.get_by_role("button", name="Load zones", exact=True).click()
        wait_for(lambda: app.zones is not None, what="zones layer")
        wait_for(lambda: tab.page.locator("#vt-zones-legend[data-loaded='1']").count(),
                 what="zones legend")
        layer, volume = app.zones, load_zones(zones_dir)
        assert layer.shape == volume.grid.shape
        assert (layer.status != 1).any(), "the test volume should have unreachable voxels"
        for plane in ("xy", "xz", "yz"):
            quads_match_slice(layer, plane)
        # the planes start through the hot point
        assert layer.cut("yz") == pytest.approx(volume.grid.axes()[0][layer.index["yz"]])
        assert abs(layer.cut("xy") - app.session.targets[KEY][2]) <= layer.h / 2 + 1e-9
        time.sleep(2.0)
        after = grey_fraction(shot(tab, "zones.png"))
        assert after > before + 0.01, f"no grey slices on screen ({before}→{after})"
        # slide the XY plane one voxel up with the keyboard on the slider in the page
        k = layer.index["xy"]
        step = 1 if k + 1 < layer.shape[2] else -1
        thumb = by_id(tab, app.panel.workspace.sliders["xy"]).locator("[role=slider]")
        thumb.focus()
        thumb.press("ArrowRight" if step > 0 else "ArrowLeft")
        wait_for(lambda: layer.index["xy"] == k + step, what="XY plane moved")
        assert layer.cut("xy") == pytest.approx(volume.grid.axes()[2][k + step])
        quads_match_slice(layer, "xy")
        gray = np.asarray(volume.gray["discomfort"])[:, :, k + step].T
        assert np.array_equal(layer.slice_gray("xy")[0], gray)
        choose(tab, app.panel.workspace.measure, "effort")
        wait_for(lambda: layer.measure == "effort", what="measure effort")
        assert np.array_equal(layer.slice_gray("xz")[0],
                              np.asarray(volume.gray["effort"])[:, layer.index["xz"], :].T)
        quads_match_slice(layer, "xz")
        # a folder that is not a zones folder: an error in the page, the layer stays
        field.fill(str(zones_dir / "chunks"))
        field.press("Enter")
        tab.page.get_by_role("button", name="Load zones", exact=True).click()
        wait_for(lambda: "zones.npz" in error_text(tab), what="error in the page")
        assert app.zones is layer
        assert tab.errors == []
    finally:
        app.unload_zones()


def uplot_data(tab: Tab, handle) -> list[list[float | None]]:
    return tab.page.evaluate(
        """uuid => { const u = window.__viserTestpoints?.uplots?.[uuid];
                     return u ? u.chart.data.map(a => Array.from(a, v =>
                         Number.isFinite(v) ? v : null)) : null; }""", handle._impl.uuid)


def avatar_fingertip(app) -> np.ndarray:
    """The fingertip of the posture the avatar was last sent (the bone poses' posture)."""
    return np.asarray(landmark_positions(app.model, app.body.q)[KEY], float)


def test_a_motion_plays_back_with_the_torque_plotted_live(app, page, motion_json):
    data = json.loads(motion_json.read_text())
    times = np.array([f["t"] for f in data["frames"]])
    track = np.array([f["landmarks"][KEY] for f in data["frames"]])
    home(app)
    tab, client = open_tab(page, "Motion")
    try:
        field = labelled_input(tab, "Motion file")
        field.fill(str(motion_json))
        field.press("Enter")
        tab.page.get_by_role("button", name="Load motion", exact=True).click()
        wait_for(lambda: app.player is not None, what="motion loaded")
        player, motion_tab = app.player, app.panel.motion
        wait_for(lambda: tab.page.locator("#vt-motion-readout").count(), what="readout")
        joint = player.joint
        torques = [f["torques"][joint] for f in data["frames"]]
        wait_for(lambda: uplot_data(tab, motion_tab.plot) is not None, what="torque plot")
        plotted = uplot_data(tab, motion_tab.plot)
        np.testing.assert_allclose(plotted[0], times)
        np.testing.assert_allclose(plotted[1], torques)          # the file's torques
        assert [v is not None for v in plotted[2]] == [True] + [False] * (len(times) - 1)
        # the first frame is shown: the avatar's fingertip is the file's
        np.testing.assert_allclose(avatar_fingertip(app), track[0], atol=1e-3)
        choose(tab, motion_tab.speed, "0.5×")
        by_id(tab, motion_tab.loop).check()
        wait_for(lambda: player.loop and player.speed == 0.5, what="speed and loop")
        tab.page.get_by_role("button", name="▶ Play", exact=True).click()
        wait_for(lambda: player.playing, what="playing")
        seen = set()
        wait_for(lambda: seen.add(player.frame()) or len(seen) > 3, timeout=10,
                 what="frames advancing")
        tab.page.get_by_role("button", name="Pause", exact=True).click()
        wait_for(lambda: not player.playing, what="paused")
        t = player.t
        assert player.start <= t <= player.end
        expected = [np.interp(t, times, track[:, k]) for k in range(3)]
        assert np.linalg.norm(avatar_fingertip(app) - expected) < 1e-3
        wait_for(lambda: abs(float(tab.page.locator("#vt-motion-readout").get_attribute(
            "data-t")) - t) < 1e-6, what="readout at the paused time")
        j = player.frame()
        wait_for(lambda: uplot_data(tab, motion_tab.plot)[2][j] is not None,
                 what="the plot's marker at the current frame")
        marker = uplot_data(tab, motion_tab.plot)[2]
        assert marker[j] == pytest.approx(torques[j])
        assert sum(v is not None for v in marker) == 1
        # scrub: type a frame's time next to the time slider
        goal = float(times[6])
        number = by_id(tab, motion_tab.time).locator("xpath=..").locator("input").last
        number.fill(f"{goal:.6f}")
        number.press("Enter")
        wait_for(lambda: abs(player.t - goal) < 1e-4, what="scrubbed")
        np.testing.assert_allclose(avatar_fingertip(app), track[6], atol=1e-3)
        # another joint's torque
        other = "right_shoulder_flexion"
        choose(tab, motion_tab.joint, other)
        wait_for(lambda: player.joint == other, what="joint chosen")
        wait_for(lambda: np.allclose(uplot_data(tab, motion_tab.plot)[1],
                                     [f["torques"][other] for f in data["frames"]]),
                 what="plot of the other joint")
        client.camera.position = (2.2, -2.1, 1.7)
        client.camera.look_at = (0.3, -0.15, 1.0)
        time.sleep(2.0)
        rgb = shot(tab, "motion.png")
        assert skin_fraction(SHOTS / "motion.png") > 0.008
        orange = (rgb[..., 0] > 200) & (np.abs(rgb[..., 1] - 140) < 35) & (rgb[..., 2] < 90)
        assert orange.sum() > 30, "the fingertip path is not drawn"
        # moving a hot point hands the avatar back to IK
        home(app)
        assert not player.active
        wait_for(lambda: np.allclose(app.body.q, app.session.q), what="avatar back on IK")
        assert tab.errors == []
    finally:
        if app.player is not None:
            app.release_motion()


def test_a_bad_motion_file_shows_an_error_and_the_server_carries_on(app, page, tmp_path):
    bad = tmp_path / "motion.json"
    bad.write_text('{"frames": "none"}')
    tab, _ = open_tab(page, "Motion")
    field = labelled_input(tab, "Motion file")
    field.fill(str(bad))
    field.press("Enter")
    tab.page.get_by_role("button", name="Load motion", exact=True).click()
    wait_for(lambda: "'frames'" in error_text(tab), what="error in the page")
    home(app)
    assert app.session.last.ok
    assert tab.errors == []

"""The *Workspace* and *Motion* tabs of the control panel: the reach envelope, the zone volume
with its three cut planes, and motion playback with the live torque plot."""

from __future__ import annotations

import html
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vitruvian.errors import InputError
from vitruvian.viewer.layers import ENVELOPE_CHAINS, PLANES, UNREACHABLE_MODES
from vitruvian.viewer.playback import SPEEDS, plot_data, torque_unit

# Assigning a viser GUI handle's `.value` carries `# type: ignore[misc]`: viser 1.1 defines
# the property's setter apart from its getter, so type checkers read it as read-only.
if TYPE_CHECKING:  # pragma: no cover
    from viser import uplot

    from vitruvian.viewer.controls import ViewerControls
    from vitruvian.viewer.playback import MotionPlayer

_MEASURE_LABELS = {"discomfort": "discomfort", "effort": "effort",
                   "joint_displacement": "joint displacement"}
_PLANE_LABELS = {"xy": "XY plane z [m]", "xz": "XZ plane y [m]", "yz": "YZ plane x [m]"}


def _chain_label(chain: str) -> str:
    for label, spec in ENVELOPE_CHAINS.items():
        if spec == chain:
            return label
    return next(iter(ENVELOPE_CHAINS))


class WorkspaceTab:
    """Reach envelope (toggle, chain) and zones (folder, measure, cut planes)."""

    def __init__(self, app: ViewerControls, tab: Any, guard: Any) -> None:
        self.app, self.tab, self._guard = app, tab, guard
        gui = app.server.gui
        self.sliders: dict[str, Any] = {}
        with tab:
            with gui.add_folder("Reach envelope"):
                self.envelope = gui.add_checkbox(
                    "Reach envelope", False,
                    hint="The chain's reach envelope as a translucent surface "
                         "(Abdel-Malek et al. 2006, §6).")
                self.chain = gui.add_dropdown("Chain", options=list(ENVELOPE_CHAINS),
                                              initial_value=_chain_label(app.envelope_chain))
                self.envelope_status = gui.add_html("")
            self.envelope.on_update(self._user(self._toggle_envelope))
            self.chain.on_update(self._user(self._set_chain))
            self._zones_box = gui.add_folder("Zones")
            with self._zones_box:
                self.zones_path = gui.add_text("Zones folder", initial_value="zones",
                                               hint="Written by: vitruvian zones TASK -o DIR")
                gui.add_button("Load zones").on_click(self._guard(self._load_zones))
                self.measure = gui.add_dropdown("Measure", options=list(_MEASURE_LABELS.values()),
                                                initial_value="discomfort")
                self.measure.on_update(self._user(self._set_measure))
                self.unreachable = gui.add_dropdown("Unreachable voxels",
                                                    options=list(UNREACHABLE_MODES),
                                                    initial_value="transparent")
                self.unreachable.on_update(self._user(self._set_unreachable))
                self.show_zones = gui.add_checkbox("Show zones", True)
                self.show_zones.on_update(self._user(self._show_zones))
                self._zone_folder = gui.add_folder("Cut planes")
                self.legend = gui.add_html(_legend_html(None))
        self.zones_changed()
        self.envelope_changed()

    def _user(self, action):
        """A GUI callback that acts only on a user's change (not our own echoes)."""
        guarded = self._guard(action)

        def run(event: Any) -> None:
            if getattr(event, "client", None) is not None:
                guarded(event)
        return run

    # ---------------------------------------------------------------- envelope
    def _toggle_envelope(self, event: Any) -> None:
        if self.envelope.value:
            self.app.show_envelope(ENVELOPE_CHAINS[self.chain.value])
        else:
            self.app.hide_envelope()

    def _set_chain(self, event: Any) -> None:
        chain = ENVELOPE_CHAINS[self.chain.value]
        if self.app.envelope is not None:
            self.app.show_envelope(chain)
        else:
            self.app.envelope_chain = chain

    def envelope_changed(self) -> None:
        layer = self.app.envelope
        self.envelope.value = layer is not None  # type: ignore[misc]
        if layer is not None:
            self.chain.value = _chain_label(layer.chain)  # type: ignore[misc]
        status = "off" if layer is None else layer.status
        state = "off" if layer is None else layer.state
        self.envelope_status.content = (
            f'<div id="vt-envelope-status" data-state="{state}" '
            f'style="font-size:0.8em;color:#555">{html.escape(status)}</div>')

    # ---------------------------------------------------------------- zones
    def _load_zones(self, event: Any) -> None:
        from vitruvian.viewer.panel import field_path

        self.app.load_zones(field_path(self.app, self.zones_path.value, "zones folder"))

    def _set_measure(self, event: Any) -> None:
        layer = self._layer()
        key = next(k for k, v in _MEASURE_LABELS.items() if v == self.measure.value)
        layer.set_measure(key)
        self._update_legend()

    def _set_unreachable(self, event: Any) -> None:
        self._layer().set_unreachable(self.unreachable.value)
        self._update_legend()

    def _show_zones(self, event: Any) -> None:
        self._layer().set_visible(bool(self.show_zones.value))

    def _layer(self):
        if self.app.zones is None:
            raise InputError("no zones loaded; give the folder written by 'vitruvian zones "
                             "TASK -o DIR' and press Load zones.")
        return self.app.zones

    def _make_cut(self, plane: str, slider: Any):
        def on_update(event: Any) -> None:
            if getattr(event, "client", None) is None or self.app.zones is None:
                return
            where = self.app.zones.set_cut(plane, float(slider.value))
            if abs(where - float(slider.value)) > 1e-9:
                slider.value = where
            self._update_legend()
        return on_update

    def zones_changed(self) -> None:
        """Rebuild the cut-plane sliders for the loaded volume."""
        gui = self.app.server.gui
        layer = self.app.zones
        self._zone_folder.remove()
        self.sliders = {}
        with self._zones_box:
            self._zone_folder = gui.add_folder("Cut planes", order=self.legend.order - 0.5)
        with self._zone_folder:
            if layer is None:
                gui.add_markdown("_no zones loaded_")
            else:
                self.zones_path.value = layer.source or self.zones_path.value  # type: ignore[misc]
                self.measure.value = _MEASURE_LABELS[layer.measure]  # type: ignore[misc]
                self.unreachable.value = layer.unreachable  # type: ignore[misc]
                self.show_zones.value = layer.visible  # type: ignore[misc]
                for plane in PLANES:
                    lo, hi = layer.cut_range(plane)
                    slider = gui.add_slider(_PLANE_LABELS[plane], min=lo, max=max(hi, lo),
                                            step=layer.h, initial_value=layer.cut(plane),
                                            hint="Slide the plane through the voxels.")
                    slider.on_update(self._make_cut(plane, slider))
                    self.sliders[plane] = slider
        self._update_legend()

    def _update_legend(self) -> None:
        self.legend.content = _legend_html(self.app.zones)


def _legend_html(layer: Any) -> str:
    if layer is None:
        return ('<div id="vt-zones-legend" data-loaded="0" style="font-size:0.8em;color:#777">'
                'Grey levels: white = least, black = most.</div>')
    lo, hi = layer.value_range()
    if layer.volume.normalise == "max":          # grey = 255·(1 − f/f_max): white is 0
        lo = min(lo, 0.0)
    n = int(np.sum(layer.status == 1))
    cuts = " · ".join(f"{p.upper()} {layer.cut(p):.3f} m" for p in PLANES)
    unreachable = ("transparent" if layer.unreachable == "transparent" else
                   '<span style="color:#d6302a">■ red</span>')
    nx, ny, nz = layer.shape
    return (f'<div id="vt-zones-legend" data-loaded="1" data-measure="{layer.measure}" '
            f'style="font-size:0.8em;line-height:1.45">'
            f'<div style="height:10px;border:1px solid #bbb;border-radius:2px;'
            f'background:linear-gradient(to right,#fff,#000)"></div>'
            f'<div style="display:flex;justify-content:space-between;color:#555">'
            f'<span>white {lo:.3g}</span><span>{_MEASURE_LABELS[layer.measure]}</span>'
            f'<span>black {hi:.3g}</span></div>'
            f'<div style="color:#555">{nx}×{ny}×{nz} voxels of {layer.h * 1000:.0f} mm, '
            f'{n} reached; unreachable: {unreachable}</div>'
            f'<div style="color:#555" id="vt-zones-cuts">{cuts}</div></div>')


class MotionTab:
    """Load a motion file, play/pause/scrub it, and plot a joint's torque live."""

    def __init__(self, app: ViewerControls, tab: Any, guard: Any) -> None:
        self.app, self.tab, self._guard = app, tab, guard
        gui = app.server.gui
        self._lock = threading.RLock()
        self.plot: Any = None
        self.time: Any = None
        self.joint: Any = None
        self._player: MotionPlayer | None = None
        with tab:
            self.path = gui.add_text("Motion file", initial_value="motion.json",
                                     hint="Written by: vitruvian motion TASK -o motion.json")
            gui.add_button("Load motion").on_click(self._guard(self._load_path))
            upload = gui.add_upload_button("Upload motion (.json)")
            upload.on_upload(self._guard(lambda e: self._load_upload(upload)))
            self.info = gui.add_html(_info_html(None))
            self._folder = gui.add_folder("Player")
        self.motion_changed()

    # ---------------------------------------------------------------- loading
    def _load_path(self, event: Any) -> None:
        from vitruvian.viewer.panel import field_path

        self.app.load_motion(field_path(self.app, self.path.value, "motion file"))

    def _load_upload(self, upload: Any) -> None:
        import tempfile

        file = upload.value
        if not file.name.lower().endswith(".json"):
            raise InputError(f"uploaded motion {file.name!r}: expected a .json motion file "
                             f"written by 'vitruvian motion'.")
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / Path(file.name).name
            path.write_bytes(file.content)
            self.app.load_motion(path, source=file.name)

    # ---------------------------------------------------------------- controls
    def motion_changed(self) -> None:
        """Rebuild the playback controls for the loaded motion."""
        gui = self.app.server.gui
        with self._lock:
            old = self._player
            if old is not None and self._on_frame in old.listeners:
                old.listeners.remove(self._on_frame)
            player = self._player = self.app.player
            self._folder.remove()
            self.plot = self.time = self.joint = None
            with self.tab:
                self._folder = gui.add_folder("Player", order=self.info.order + 0.5)
            with self._folder:
                if player is None:
                    gui.add_markdown("_no motion loaded_")
                    self.info.content = _info_html(None)
                    return
                self.path.value = player.source or self.path.value  # type: ignore[misc]
                self.buttons = gui.add_button_group("Playback", ("▶ Play", "Pause",
                                                                 "Start"))
                self.buttons.on_click(self._guard(self._button))
                step = float(np.min(np.diff(player.times)))        # one frame
                self.time = gui.add_slider("Time [s]", min=player.start,
                                           max=player.end, step=max(step, 1e-3),
                                           initial_value=player.start,
                                           hint="Drag to scrub (pauses the playback).")
                self.time.on_update(self._scrub)
                self.readout = gui.add_html("")
                self.plot = gui.add_uplot(
                    plot_data(player), self._series(player), title=self._title(player),
                    axes=self._axes(player), scales=self._scales(player),
                    legend={"show": False}, aspect=1.25)
                joints = [d for d in player.motion.dof_names
                          if np.any(player.torque(d) != 0)] or list(player.motion.dof_names)
                if player.joint not in joints:
                    joints.insert(0, player.joint)
                self.joint = gui.add_dropdown("Joint", options=joints,
                                              initial_value=player.joint,
                                              hint="Whose torque is plotted.")
                self.joint.on_update(self._guard(lambda e: player.set_joint(self.joint.value)))
                self.speed = gui.add_dropdown("Speed", options=list(SPEEDS),
                                              initial_value="1×")
                self.speed.on_update(self._guard(
                    lambda e: player.set_speed(SPEEDS[self.speed.value])))
                self.loop = gui.add_checkbox("Loop", player.loop)
                self.loop.on_update(lambda e: setattr(player, "loop", bool(self.loop.value)))
                self.follow = gui.add_checkbox(
                    "Avatar follows the motion", player.active,
                    hint="Off (or moving a hot point) hands the avatar back to IK.")
                self.follow.on_update(self._guard(self._follow))
            self.info.content = _info_html(player)
            player.listeners.append(self._on_frame)
        self._on_frame(player)

    def body_changed(self) -> None:
        """The task's body changed: say again whether it is the motion's."""
        with self._lock:
            self.info.content = _info_html(self._player)

    @staticmethod
    def _series(player: MotionPlayer) -> tuple[uplot.Series, ...]:
        unit = torque_unit(player.model, player.joint)
        return ({"label": "t [s]"},
                {"label": f"{player.joint} [{unit}]", "stroke": "#266eb4", "width": 2},
                {"label": "now", "stroke": "#d6302a", "width": 0,
                 "points": {"show": True, "size": 10, "fill": "#d6302a",
                            "stroke": "#d6302a"}})

    @staticmethod
    def _scales(player: MotionPlayer) -> dict[str, uplot.Scale]:
        """Seconds on x (not dates); y fixed to the torque's range (the marker series is NaN
        but at one frame, so the range must not come from the data)."""
        tau = player.torque()
        lo, hi = float(np.min(tau)), float(np.max(tau))
        pad = 0.06 * (hi - lo) if hi > lo else max(1.0, abs(hi) * 0.1)
        return {"x": {"time": False}, "y": {"auto": False, "range": [lo - pad, hi + pad]}}

    @staticmethod
    def _axes(player: MotionPlayer) -> tuple[uplot.Axis, ...]:
        return ({"label": "time [s]", "space": 40},
                {"label": torque_unit(player.model, player.joint), "size": 56, "space": 18})

    @staticmethod
    def _title(player: MotionPlayer) -> str:
        return f"{player.joint} torque [{torque_unit(player.model, player.joint)}]"

    def _button(self, event: Any) -> None:
        player = self._require()
        choice = str(self.buttons.value)
        if "Play" in choice:
            player.play()
        elif "Pause" in choice:
            player.pause()
        else:
            player.pause()
            player.seek(player.start)

    def _scrub(self, event: Any) -> None:
        if getattr(event, "client", None) is None or self._player is None:
            return
        player, value = self._player, float(self.time.value)   # read before pause() echoes
        player.pause()
        self._guard(lambda e: player.seek(value))()

    def _follow(self, event: Any) -> None:
        player = self._require()
        if self.follow.value and not player.active:
            player.seek(player.t)
        elif not self.follow.value and player.active:
            self.app.release_motion()

    def _require(self) -> MotionPlayer:
        if self.app.player is None:
            raise InputError("no motion loaded; give a motion file written by 'vitruvian "
                             "motion TASK -o motion.json' and press Load motion.")
        return self.app.player

    def _on_frame(self, player: MotionPlayer) -> None:
        """After each shown posture (playback thread or a page action): time, plot, readout."""
        with self._lock:
            if player is not self._player or self.plot is None:
                return
            with self.app.server.atomic():
                self.time.value = round(player.t, 6)
                if self.follow.value != player.active:
                    self.follow.value = player.active  # type: ignore[misc]
                if self.joint.value != player.joint:
                    self.joint.value = player.joint
                title = self._title(player)
                if self.plot.title != title:
                    self.plot.title = title
                    self.plot.series = self._series(player)
                    self.plot.axes = self._axes(player)
                    self.plot.scales = self._scales(player)
                self.plot.data = plot_data(player)
                self.readout.content = _readout_html(player)


def _info_html(player: MotionPlayer | None) -> str:
    if player is None:
        return ('<div id="vt-motion-info" data-loaded="0" style="font-size:0.8em;color:#777">'
                'Play a motion back: vitruvian motion TASK -o motion.json</div>')
    totals = player.motion.totals
    peaks = totals.get("peak_torque") or {}
    root = set(player.model.groups.get("pelvis", ()))
    joints = {k: float(v) for k, v in peaks.items()
              if k not in root and torque_unit(player.model, k) == "N·m"}
    peak = max(joints.items(), key=lambda kv: kv[1]) if joints else None
    name = html.escape(Path(player.source).name or "motion")
    status = html.escape(str(totals.get("status", "?")))
    lines = [f"<b>{name}</b> · {len(player.times)} frames · {player.duration:.2f} s · {status}"]
    if peak is not None:
        lines.append(f"peak torque {peak[1]:.1f} N·m ({html.escape(peak[0])})")
    if "work" in totals:
        lines.append(f"work {float(totals['work']):.1f} J")
    warn = ""
    if player.body_mismatch > 5e-3:
        warn = (f'<div style="color:#b25e00">this body differs from the motion\'s: its '
                f'landmarks are up to {player.body_mismatch * 1000:.0f} mm apart (the joint '
                f'angles are replayed as they are)</div>')
    return (f'<div id="vt-motion-info" data-loaded="1" style="font-size:0.8em;'
            f'line-height:1.45;color:#444">{" · ".join(lines[:1])}<br>'
            f'{" · ".join(lines[1:])}{warn}</div>')


def _readout_html(player: MotionPlayer) -> str:
    j = player.frame()
    tau = float(player.torque()[j])
    unit = torque_unit(player.model, player.joint)
    state = "playing" if player.playing else ("paused" if player.active else "IK")
    return (f'<div id="vt-motion-readout" data-t="{player.t:.6f}" data-frame="{j}" '
            f'data-state="{state}" style="font-size:0.82em">'
            f't = <b id="vt-motion-t">{player.t:.3f}</b> s · frame {j + 1}/'
            f'{len(player.times)} · τ = <b>{tau:.1f}</b> {unit} · {state}</div>')


__all__ = ["MotionTab", "WorkspaceTab"]

"""The interactive viewer (Abdel-Malek et al. 2006, §3.4): drag hot points, watch the posture
follow.

The viewer has three parts (see docs/viewer.md, "Architecture"):

- the **session** (:class:`~.session.IKSession`): the task, its posture problem, the hot
  points, warm starts and results, solved on a worker thread; no viser;
- the **scene** (:class:`~.scene.Scene`): what is drawn (avatar, obstacles, hot points,
  layers); every viser scene handle stays inside it;
- the **controller**, :class:`ViewerApp` here: it turns GUI and scene events into session
  calls and the session's results into scene updates. The control panel (:mod:`.panel`) and
  its tabs talk to it through :class:`~.controls.ViewerControls` only.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, VitruvianError
from vitruvian.geometry import as_vector3
from vitruvian.kinematics import landmark_positions
from vitruvian.model import Model
from vitruvian.posture.taskfile import Task
from vitruvian.viewer._deps import viser
from vitruvian.viewer.body import BodyView
from vitruvian.viewer.layers import EnvelopeLayer, ZoneLayer, load_zone_volume
from vitruvian.viewer.playback import MotionPlayer, load_motion
from vitruvian.viewer.scene import Layer, Scene
from vitruvian.viewer.session import (
    DEFAULT_TASK,
    Frame,
    IKMode,
    IKSession,
    default_chain,
    posture_task_data,
    task_data,
)

__all__ = ["DEFAULT_TASK", "ViewerApp", "posture_task_data"]

_REACHED = 2e-3            # a hot point within this distance [m] is drawn as reached


class ViewerApp:
    """A running viewer for one task: the controller between the session, the scene and the
    control panel.

    Args:
        task: A task file path, a task object (dict) or None for a free reach.
        host: Interface to bind; ``127.0.0.1`` (this machine only) unless told otherwise.
        port: TCP port (0 picks a free one; see :attr:`port`).
        output: Folder for exported files.
        body: ``"skin"`` (the anthropometric skin when available) or ``"capsules"``.
        shadows: Cast shadows (off is lighter for software-rendered browsers).
        envelope: Show the reach envelope at start: True (the chain of the first hot point's
            arm with the spine) or a chain such as ``"spine,left_arm"``.
        zones: A zones output directory (``vitruvian zones TASK -o DIR``) to show at start.
        motion: A motion file (``vitruvian motion TASK -o motion.json``) to play.
        root: The folder below which the page's file fields (task, zones, motion) may read;
            default the working folder.

    Raises:
        InputError: a bad task file, zones directory or motion file (the server is not left
            running).
    """

    def __init__(self, task: str | Path | dict | None = None, *, host: str = "127.0.0.1",
                 port: int = 8080, output: str | Path = "out/viewer",
                 body: str = "skin", shadows: bool = True, verbose: bool = False,
                 envelope: bool | str = False, zones: str | Path | None = None,
                 motion: str | Path | None = None, root: str | Path | None = None) -> None:
        data, base = task_data(task)
        self.envelope: EnvelopeLayer | None = None
        self.zones: ZoneLayer | None = None
        self.player: MotionPlayer | None = None
        self.mocap_layer: Any = None
        self._pose_lock = threading.RLock()
        self._zones_lock = threading.Lock()
        self._zones_serial = 0
        self.output = Path(output)
        #: The page's file fields read only below this folder (default: the working folder
        #: the server was started in).
        self.root = Path(root if root is not None else Path.cwd()).resolve()
        self.errors: list[str] = []
        self._times: deque[float] = deque(maxlen=60)
        self._frame_lock = threading.Lock()
        self._panel_dirty = threading.Event()
        self._closing = False
        self.session = IKSession(data, base=base, publish=self._publish, on_error=self.error,
                                 on_task=self._task_changed)
        self.envelope_chain = default_chain(self.session.task)
        self.server = viser.ViserServer(host=host, port=port, label="vitruvian",
                                        verbose=verbose)
        self.host = host
        self.port = int(self.server.get_port())
        self.server.gui.configure_theme(control_layout="floating", control_width="medium",
                                        show_logo=False, show_share_button=False,
                                        brand_color=(38, 110, 180))
        self.scene = Scene(self.server, self.model, self.session.q, body_source=body,
                           shadows=shadows, on_drag=self._dragged, on_turn=self._turned,
                           on_click=self._clicked_body)
        self.scene.body.free = self.task.problem.free_indices
        from vitruvian.viewer.panel import Panel

        self.panel = Panel(self)
        self.scene.show_task(self.model, self.task, self.session.targets, self.session.q)
        self.server.on_client_connect(self.scene.set_default_camera)
        self.session.on_compiled = self._panel_dirty.set
        self.session.update()
        self._panel_thread = threading.Thread(target=self._panel_loop, name="vitruvian-panel",
                                              daemon=True)
        self._panel_thread.start()
        try:
            if envelope:
                self.show_envelope(envelope if isinstance(envelope, str) else None)
            if zones is not None:
                self.load_zones(zones)
            if motion is not None:
                self.load_motion(motion)
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------- what the panel reads
    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        return f"http://{host}:{self.port}"

    @property
    def model(self) -> Model:
        return self.session.model

    @property
    def task(self) -> Task:
        return self.session.task

    @property
    def body(self) -> BodyView:
        """The avatar (see :class:`~.body.BodyView`)."""
        return self.scene.body

    @property
    def q(self) -> np.ndarray:
        """The IK posture (n_dof,) [rad or m]."""
        return self.session.q

    @property
    def targets(self) -> dict[str, tuple[float, float, float]]:
        """The hot points where they are now [m] (a copy)."""
        return dict(self.session.targets)

    @property
    def last(self) -> Frame | None:
        """The last posture the session published."""
        return self.session.last

    @property
    def compiled(self) -> bool:
        """Whether the compiled SQP of the current problem is ready."""
        return self.session.compiled

    @property
    def closing(self) -> bool:
        return self._closing

    @property
    def shown_q(self) -> np.ndarray:
        """The posture the avatar shows (n_dof,) [rad or m]: the motion's while one plays,
        else the IK posture."""
        player = self.player
        if player is not None and player.active and len(player.q):
            return player.q
        return self.session.q

    @property
    def layers(self) -> Mapping[str, Layer]:
        """The layers shown, by name."""
        return self.scene.layers

    def rate(self) -> float:
        """Postures per second over the last second of activity."""
        with self._frame_lock:
            times = [t for t in self._times if t > time.perf_counter() - 1.0]
        return float(len(times))

    def add_layer(self, name: str, layer: Layer) -> None:
        """Add a drawable that follows the posture (see :class:`~.scene.Layer`); a layer of
        the same name is removed first."""
        self.scene.add_layer(name, layer, self.model, self.shown_q)

    def remove_layer(self, name: str) -> None:
        self.scene.remove_layer(name)

    # ---------------------------------------------------------------- task edits
    def set_hot_point(self, key: str, position: Any) -> None:
        """Move hot point ``key`` to ``position`` [m] (as the gizmo and the panel do); a
        motion being shown hands the avatar back to IK."""
        position = as_vector3(position, f"hot point {key!r}")
        if key not in self.session.targets:
            raise InputError(f"{key!r} is not a hot point; the hot points are "
                             f"{', '.join(self.session.targets) or 'none'}.")
        self.release_motion()
        self.scene.move_hot_point(key, position)
        self.session.update({key: position})
        self.panel.hot_point_moved(key, position)

    def add_hot_point(self, landmark: str) -> None:
        """Make landmark ``landmark`` a hot point, where it is now."""
        if landmark not in self.session.targets and self.model.has_landmark(landmark):
            self.release_motion()
        self.session.add_target(landmark)

    def remove_hot_point(self, key: str) -> None:
        self.session.remove_target(key)

    def set_orientation(self, segment: str, on: bool) -> None:
        """Turn the orientation hot point of ``segment`` (e.g. right_hand) on or off."""
        self.session.set_orientation(segment, on)

    def set_ik_mode(self, mode: IKMode) -> None:
        """``"advanced"`` (the optimised posture) or ``"standard"`` (least-squares) IK."""
        self.session.set_mode(mode)

    def edit_task(self, change: Callable[[dict], None]) -> None:
        """Change the task: ``change(data)`` edits a copy of the task object (see
        :meth:`~.session.IKSession.edit`)."""
        self.session.edit(change)

    def load_task(self, data: dict, *, base: Path | None = None) -> None:
        """Replace the task by a whole task object (paths in it relative to ``base``)."""
        self.session.replace(data, base=base)

    def task_file_data(self) -> dict:
        """The task object with the hot points where they are now (for saving)."""
        return self.session.current_data()

    # ---------------------------------------------------------------- workspace layers
    def show_envelope(self, chain: str | None = None) -> EnvelopeLayer:
        """Show the reach envelope of ``chain`` (e.g. ``"spine,right_arm"``; default the
        last chain shown, at first the first hot point's arm with the spine) as a
        translucent surface; it is rebuilt when the body or the task's posture changes."""
        from vitruvian.workspace.chain import parse_chain

        chain = chain or self.envelope_chain
        parse_chain(chain, self.model)                 # a bad chain fails here, by name
        self.envelope_chain = chain
        if self.envelope is not None:
            self.envelope.set_chain(chain)
        else:
            self.envelope = EnvelopeLayer(self.server, chain=chain,
                                          base=lambda: self.session.task.problem.q_initial,
                                          on_change=self._envelope_changed,
                                          on_error=self.error)
            self.add_layer("reach_envelope", self.envelope)
        self._envelope_changed()
        return self.envelope

    def hide_envelope(self) -> None:
        self.remove_layer("reach_envelope")
        self.envelope = None
        self._envelope_changed()

    def _envelope_changed(self) -> None:
        panel = getattr(self, "panel", None)       # the envelope may report before the panel
        if panel is not None:
            panel.envelope_changed()

    def load_zones(self, directory: str | Path, *, measure: str | None = None) -> ZoneLayer:
        """Show a zones output directory with its three cut planes (replacing any shown).

        Raises:
            InputError: not a zones directory, or an unknown measure.
        """
        with self._zones_lock:
            volume = load_zone_volume(directory)
            old = self.zones
            cuts = None
            if old is not None:
                cuts = {plane: old.cut(plane) for plane in old.index}
            elif self.session.targets:                 # through the first hot point
                where = next(iter(self.session.targets.values()))
                cuts = {"xy": where[2], "xz": where[1], "yz": where[0]}
            # a fresh scene name, so that removing the old layer leaves the new one's nodes
            self._zones_serial += 1
            layer = ZoneLayer(self.server, volume, source=str(directory), cuts=cuts,
                              name=f"/workspace/zones/{self._zones_serial}",
                              measure=measure or (old.measure if old is not None
                                                  else "discomfort"),
                              unreachable=old.unreachable if old is not None
                              else "transparent")
            self.zones = layer
            self.add_layer("zones", layer)
            self.panel.zones_changed()
            return layer

    def unload_zones(self) -> None:
        """Remove the zone volume and its planes."""
        self.remove_layer("zones")
        self.zones = None
        self.panel.zones_changed()

    # ---------------------------------------------------------------- motion playback
    def load_motion(self, path: str | Path, *, source: str | None = None) -> MotionPlayer:
        """Load a motion file and show its first frame (playback is paused).

        Raises:
            InputError: not a motion file, or DOFs the model does not have.
        """
        from vitruvian.viewer.mocap_layer import MocapLayer, read_marker_tracks

        motion = load_motion(path)
        player = MotionPlayer(motion, self.model, self._show_motion,
                              rest=self.session.q, source=source or str(path))
        old, self.player = self.player, player
        if old is not None:
            old.close()
        self.scene.show_motion_paths(player.paths())
        # a captured trial's markers, virtual markers and error lines (files of 'vitruvian
        # mocap ik'), following the player; predicted motions have none
        if self.mocap_layer is not None:
            self.mocap_layer.remove()
        tracks = read_marker_tracks(Path(str(path).strip()).expanduser())
        self.mocap_layer = None if tracks is None else MocapLayer(self.server, tracks)
        if self.mocap_layer is not None:
            self.mocap_layer.follow(player)
        player.seek(player.start)
        self.panel.motion_changed()
        return player

    def release_motion(self) -> None:
        """Hand the avatar back to IK (the motion stays loaded)."""
        player = self.player
        if player is None or not player.active:
            return
        player.release()
        self._show_motion(self.session.q)

    def _show_motion(self, q: np.ndarray) -> None:
        with self._pose_lock:
            self.scene.show_posture(self.model, q)

    # ---------------------------------------------------------------- scene events
    def _dragged(self, key: str, where: tuple[float, float, float]) -> None:
        self.release_motion()
        self.session.update({key: where})
        self.panel.hot_point_moved(key, where)

    def _turned(self, key: str, R_world_gizmo: np.ndarray) -> None:
        self.release_motion()
        self.session.turn(key, R_world_gizmo)

    def _clicked_body(self, origin: np.ndarray, direction: np.ndarray) -> None:
        """Make the landmark nearest the clicked ray (within 12 cm) a hot point."""
        points = landmark_positions(self.model, self.session.q)
        best, best_d = None, 0.12
        for name, p in points.items():
            v = np.asarray(p, float) - origin
            d = float(np.linalg.norm(v - (v @ direction) * direction))
            if d < best_d:
                best, best_d = name, d
        if best is None:
            self.error("no landmark near the clicked point; pick one from the list instead.")
            return
        self.panel.select_landmark(best)
        self.add_hot_point(best)

    # ---------------------------------------------------------------- session events
    def _task_changed(self, task: Task) -> None:
        """Called on the IK worker after the task was rebuilt."""
        self.scene.set_body(task.model, self.session.q, task.problem.free_indices)
        self.scene.show_task(task.model, task, self.session.targets, self.session.q)
        self.panel.task_changed(task)
        player = self.player
        if player is not None:
            try:
                player.set_model(task.model, rest=self.session.q)
            except VitruvianError as err:
                self.release_motion()
                self.error(str(err))
            else:
                player.refresh()
                self.panel.body_changed()

    def _publish(self, frame: Frame) -> None:
        """Called on the IK worker for each new posture: send the posture out (the avatar
        stays on the motion while one is shown)."""
        with self._pose_lock:
            player = self.player
            following = player is not None and player.active
            if not following:
                self.scene.body.update(frame.q)
            self.scene.show_reach(self._misses(frame))
            shown = self.shown_q if following else frame.q
            self.scene.show_posture(self.model, shown, body=False)
        with self._frame_lock:
            self._times.append(time.perf_counter())
        self._panel_dirty.set()

    def _misses(self, frame: Frame) -> dict[str, tuple[np.ndarray, np.ndarray] | None]:
        """For each hot point, None when reached, else (where its point is, the hot point)."""
        out: dict[str, tuple[np.ndarray, np.ndarray] | None] = {}
        landmarks = None
        for key, error in frame.target_errors.items():
            if error < _REACHED:
                out[key] = None
                continue
            if landmarks is None:
                landmarks = landmark_positions(self.model, frame.q)
            point = next((t.point for t in self.task.problem.reaches if t.key == key), key)
            at = np.asarray(landmarks[point], float)
            out[key] = (at, np.asarray(frame.targets.get(key, at), float))
        return out

    # ---------------------------------------------------------------- running
    def error(self, message: str) -> None:
        """Show an error in the page (the server carries on)."""
        self.errors.append(message)
        if hasattr(self, "panel"):
            self.panel.show_error(message)

    def wait_idle(self, timeout: float = 60.0) -> bool:
        ok = self.session.wait_idle(timeout)
        self.panel.refresh(force=True)
        return ok

    def serve_forever(self) -> None:
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self) -> None:
        self._closing = True
        if self.player is not None:
            self.player.close()
        self._panel_dirty.set()
        self.session.close()
        self.server.stop()

    def _panel_loop(self) -> None:
        while not self._closing:
            self._panel_dirty.wait()
            if self._closing:
                return
            self._panel_dirty.clear()
            try:
                self.panel.refresh()
            except (RuntimeError, VitruvianError) as err:   # e.g. a handle removed meanwhile
                self.errors.append(f"panel: {err}")
            time.sleep(0.08)                                   # ≤ 12 panel refreshes/s

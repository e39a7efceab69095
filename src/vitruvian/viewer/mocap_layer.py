"""A captured trial in the viewer: the measured markers, the model's virtual markers and the
error line between each pair, drawn at the frame the motion player shows.

The data come from a motion file written by ``vitruvian mocap ik`` (frames with ``markers``,
``virtual_markers`` and ``marker_errors``, see :func:`vitruvian.mocap.ik.motion_dict`).
Colours: measured markers orange, virtual markers blue, error lines red.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError

MEASURED_RGB = (245, 130, 20)
VIRTUAL_RGB = (40, 110, 230)
ERROR_RGB = (220, 30, 30)
POINT_SIZE = 0.014              # [m]


@dataclass(frozen=True)
class MarkerTracks:
    """Marker trajectories of a captured trial and of the model fitted to it.

    Attributes:
        times: (n,) [s]. names: marker names (m,). measured: (n, m, 3) [m], NaN where the
        marker is not seen. virtual: (n, m, 3) [m], the model's markers. errors: (n, m) [m].
    """

    times: np.ndarray
    names: tuple[str, ...]
    measured: np.ndarray
    virtual: np.ndarray
    errors: np.ndarray

    def frame(self, t: float) -> int:
        """Index of the frame nearest ``t`` [s]."""
        return int(np.argmin(np.abs(self.times - float(t))))

    def geometry(self, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frame ``j``'s seen measured markers (k, 3), virtual markers (m, 3) and error line
        segments (k, 2, 3) [m] (measured → virtual), as float32 for the scene."""
        measured, virtual = self.measured[j], self.virtual[j]
        seen = np.all(np.isfinite(measured), axis=1) & np.all(np.isfinite(virtual), axis=1)
        shown = np.all(np.isfinite(virtual), axis=1)
        segments = np.stack([measured[seen], virtual[seen]], axis=1)
        return (measured[seen].astype(np.float32), virtual[shown].astype(np.float32),
                segments.astype(np.float32))


def read_marker_tracks(path: str | Path) -> MarkerTracks | None:
    """The marker tracks of a motion file, or None when it has none (a predicted motion).

    Raises:
        InputError: the file is not JSON, or its marker entries are malformed.
    """
    from vitruvian.io.model_file import read_json

    data = read_json(path, what="motion file")
    frames = data.get("frames") if isinstance(data, dict) else None
    if not isinstance(frames, list) or not frames or "virtual_markers" not in frames[0]:
        return None
    names = tuple(data.get("marker_names") or frames[0]["virtual_markers"].keys())

    def table(key: str) -> np.ndarray:
        out = np.full((len(frames), len(names), 3), np.nan)
        for j, frame in enumerate(frames):
            values = frame.get(key) or {}
            for k, name in enumerate(names):
                value = values.get(name)
                if value is not None:
                    out[j, k] = value
        return out

    try:
        measured, virtual = table("markers"), table("virtual_markers")
        errors = np.array([[np.nan if (f.get("marker_errors") or {}).get(n) is None
                            else float(f["marker_errors"][n]) for n in names] for f in frames])
        times = np.array([float(f["t"]) for f in frames])
    except (KeyError, TypeError, ValueError) as err:
        raise InputError(f"motion file {str(path)!r}: malformed marker entries ({err}).") from err
    return MarkerTracks(times, names, measured, virtual, errors)


class MocapLayer:
    """Draws :class:`MarkerTracks` in a viser scene and follows a time.

    Args:
        server: A ``viser.ViserServer``.
        tracks: The trial's marker tracks.
        name: Scene node prefix.
    """

    def __init__(self, server: Any, tracks: MarkerTracks, *, name: str = "/mocap") -> None:
        self.server, self.tracks, self.name = server, tracks, name
        self.visible = True
        self.j = -1
        self._handles: dict[str, Any] = {}

    def show_time(self, t: float) -> int:
        """Draw the frame nearest ``t`` [s]; returns its index."""
        j = self.tracks.frame(t)
        if j != self.j:
            self.show_frame(j)
        return j

    def show_frame(self, j: int) -> None:
        """Draw frame ``j`` (markers, virtual markers, error lines)."""
        self.j = int(j)
        if not self.visible:
            return
        measured, virtual, segments = self.tracks.geometry(self.j)
        scene = self.server.scene
        self._put("measured", measured, lambda pts: scene.add_point_cloud(
            f"{self.name}/measured", pts, colors=MEASURED_RGB, point_size=POINT_SIZE,
            point_shape="circle"))
        self._put("virtual", virtual, lambda pts: scene.add_point_cloud(
            f"{self.name}/virtual", pts, colors=VIRTUAL_RGB, point_size=POINT_SIZE,
            point_shape="square"))
        self._put("errors", segments, lambda pts: scene.add_line_segments(
            f"{self.name}/errors", pts, colors=ERROR_RGB, thickness=2.0,
            thickness_units="screen"))

    def _put(self, key: str, points: np.ndarray, make: Any) -> None:
        handle = self._handles.get(key)
        if len(points) == 0:
            if handle is not None:
                handle.remove()
                del self._handles[key]
            return
        if handle is None or len(handle.points) != len(points):
            if handle is not None:
                handle.remove()
            self._handles[key] = make(points)
        else:
            handle.points = points

    def shown(self) -> dict[str, np.ndarray]:
        """The points drawn now, by kind (``"measured"``, ``"virtual"`` markers (n, 3) and
        ``"errors"`` lines (n, 2, 3), world [m], as the scene holds them); an empty kind is
        absent."""
        return {key: np.asarray(handle.points) for key, handle in self._handles.items()}

    def set_visible(self, visible: bool) -> None:
        self.visible = bool(visible)
        if not self.visible:
            self.remove()
        elif self.j >= 0:
            self.show_frame(self.j)

    def follow(self, player: Any) -> None:
        """Redraw whenever ``player`` (a :class:`~vitruvian.viewer.playback.MotionPlayer`)
        changes time."""
        player.listeners.append(lambda p: self.show_time(p.t))

    def remove(self) -> None:
        for handle in self._handles.values():
            handle.remove()
        self._handles.clear()


__all__ = ["MarkerTracks", "MocapLayer", "read_marker_tracks"]

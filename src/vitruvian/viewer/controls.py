"""What the control panel and its tabs may use of the viewer: :class:`ViewerControls`.

The panel (:mod:`.panel`, :mod:`.tabs`, :mod:`.assessment`) is written against these
protocols, not against :class:`~vitruvian.viewer.ViewerApp`: it reads the task and the
latest posture, asks for changes (hot points, task edits, layers, motion) and builds GUI
widgets with ``server.gui``. It never touches the posture problem, the session's worker or a
scene node; a test can drive a tab with a small stand-in that has just these members.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from viser import ViserServer

    from vitruvian.model import Model
    from vitruvian.posture.taskfile import Task
    from vitruvian.viewer.layers import EnvelopeLayer, ZoneLayer
    from vitruvian.viewer.playback import MotionPlayer
    from vitruvian.viewer.scene import Layer
    from vitruvian.viewer.session import Frame, IKMode


class BodyControls(Protocol):
    """The avatar's display settings (implemented by :class:`~.body.BodyView`)."""

    @property
    def regions(self) -> tuple[str, ...]: ...

    def base_rgb(self) -> tuple[int, int, int]: ...

    def set_style(self, style: Any) -> None: ...

    def set_discomfort_colours(self, on: bool) -> None: ...

    def set_skeleton(self, on: bool) -> None: ...

    def set_landmarks(self, on: bool) -> None: ...

    def set_region_colours(self, colours: Mapping[str, tuple[int, int, int]]) -> None: ...


class LayerHost(Protocol):
    """A viewer that shows layers following the posture (enough for the Ergonomics tab)."""

    server: ViserServer              # the viser server: its ``gui`` and ``atomic()`` only

    @property
    def model(self) -> Model: ...

    @property
    def shown_q(self) -> np.ndarray: ...

    @property
    def body(self) -> Any: ...       # a BodyControls

    @property
    def closing(self) -> bool: ...

    def add_layer(self, name: str, layer: Layer) -> None: ...

    def remove_layer(self, name: str) -> None: ...


class ViewerControls(LayerHost, Protocol):
    """Everything the control panel uses (implemented by :class:`~.app.ViewerApp`)."""

    root: Path                       # the page's file fields read only below this folder
    output: Path                     # exported files go here
    envelope: EnvelopeLayer | None
    envelope_chain: str
    zones: ZoneLayer | None
    player: MotionPlayer | None

    # ------------------------------------------------------------ read
    @property
    def task(self) -> Task: ...

    @property
    def q(self) -> np.ndarray: ...

    @property
    def targets(self) -> dict[str, tuple[float, float, float]]: ...

    @property
    def last(self) -> Frame | None: ...

    @property
    def compiled(self) -> bool: ...

    def rate(self) -> float: ...

    # ------------------------------------------------------------ change
    def set_hot_point(self, key: str, position: Any) -> None: ...

    def add_hot_point(self, landmark: str) -> None: ...

    def remove_hot_point(self, key: str) -> None: ...

    def set_orientation(self, segment: str, on: bool) -> None: ...

    def set_ik_mode(self, mode: IKMode) -> None: ...

    def edit_task(self, change: Callable[[dict], None]) -> None: ...

    def load_task(self, data: dict, *, base: Path | None = None) -> None: ...

    def task_file_data(self) -> dict: ...

    def show_envelope(self, chain: str | None = None) -> EnvelopeLayer: ...

    def hide_envelope(self) -> None: ...

    def load_zones(self, directory: str | Path, *, measure: str | None = None
                   ) -> ZoneLayer: ...

    def load_motion(self, path: str | Path, *, source: str | None = None
                    ) -> MotionPlayer: ...

    def release_motion(self) -> None: ...

    def error(self, message: str) -> None: ...


__all__ = ["BodyControls", "LayerHost", "ViewerControls"]

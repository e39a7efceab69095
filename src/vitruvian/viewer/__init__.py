"""The interactive viewer (Abdel-Malek et al. 2006, §3.4): drag hot points in the browser, watch the
posture follow.

Example (starts a server)::

    from vitruvian.viewer import ViewerApp
    app = ViewerApp("examples/tasks/seated_dashboard_reach.yaml", port=8080)
    app.url            # 'http://127.0.0.1:8080'

Built on viser (the ``viewer`` extra). :func:`view` draws a ``(model, state)`` and returns a
handle with ``update(state)``; :class:`ViewerApp` is the full application behind
``vitruvian serve``, with the workspace layers (:class:`EnvelopeLayer`, :class:`ZoneLayer`)
and motion playback (:class:`MotionPlayer`). Its parts: the session (:class:`IKSession`,
no viser), the scene (:class:`Scene`, every scene handle) and the controller
(:class:`ViewerApp`); the panel sees only :class:`ViewerControls`.
"""

from __future__ import annotations

from typing import Any

from vitruvian.viewer._deps import viser
from vitruvian.viewer.app import ViewerApp
from vitruvian.viewer.body import BodyView, body_mesh, capsule_body
from vitruvian.viewer.controls import ViewerControls
from vitruvian.viewer.layers import EnvelopeLayer, ZoneLayer
from vitruvian.viewer.playback import MotionPlayer
from vitruvian.viewer.scene import Layer, Scene
from vitruvian.viewer.session import Frame, IKSession, standard_ik


def view(model: Any, state: Any, *, host: str = "127.0.0.1", port: int = 8080) -> BodyView:
    """Draw ``(model, state)`` in a new viser server; returns a handle with ``update(state)``.

    The handle never owns the state: call ``handle.update(new_state)`` to re-pose it.
    """
    server = viser.ViserServer(host=host, port=port, label="vitruvian")
    server.scene.set_up_direction("+z")
    from vitruvian.viewer.scene import draw_floor

    draw_floor(server)
    handle = BodyView(server, model, getattr(state, "q", state))
    handle.server = server
    return handle


__all__ = [
    "BodyView",
    "EnvelopeLayer",
    "Frame",
    "IKSession",
    "Layer",
    "MotionPlayer",
    "Scene",
    "ViewerApp",
    "ViewerControls",
    "ZoneLayer",
    "body_mesh",
    "capsule_body",
    "standard_ik",
    "view",
]

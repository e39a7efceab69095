"""The viewer's scene part: what is drawn. :class:`Scene` owns every viser scene node of the
viewer (lights, floor, the avatar, obstacles, the seat, hot-point gizmos, markers and error
lines, motion paths, and the layers); nothing else holds a scene handle. It is told what to
show by explicit methods and reports the user's scene gestures (a gizmo dragged or turned,
the body clicked) through the callbacks it was built with.

A *layer* is anything with ``update(model, q)`` and ``remove()``; add one with
:meth:`vitruvian.viewer.ViewerApp.add_layer` (reach envelopes, workspace zones, muscle lines
and motion playback plug in here) and it is re-drawn with every posture.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np

from vitruvian.geometry import as_vector3, matrix_from_quaternion, quaternion_from_matrix
from vitruvian.kinematics import segment_poses
from vitruvian.model import Model
from vitruvian.viewer.body import BodyView, body_mesh

OBSTACLE_RGB = (120, 140, 165)
OK_RGB, BAD_RGB = (40, 170, 90), (220, 60, 50)    # a hot point reached / not reached
PATH_RGB = (235, 140, 30)                        # a motion's end-effector path


class Layer(Protocol):
    """A drawable that follows the posture (e.g. a reach envelope, muscle lines)."""

    def update(self, model: Model, q: np.ndarray) -> None: ...

    def remove(self) -> None: ...


def draw_floor(server: Any) -> Any:
    return server.scene.add_grid("/floor", width=6.0, height=6.0, plane="xy",
                                 cell_size=0.25, section_size=1.0,
                                 cell_color=(210, 214, 220), section_color=(160, 168, 180),
                                 plane_color=(246, 247, 249), plane_opacity=1.0,
                                 shadow_opacity=0.18, position=(0.0, 0.0, -0.001))


def _rotation_to(normal: np.ndarray) -> np.ndarray:
    """wxyz quaternion rotating +z onto ``normal``."""
    z = np.array([0.0, 0.0, 1.0])
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    axis = np.cross(z, n)
    s, c = np.linalg.norm(axis), float(z @ n)
    if s < 1e-9:
        return np.array([1.0, 0, 0, 0]) if c > 0 else np.array([0.0, 1.0, 0, 0])
    angle = np.arctan2(s, c)
    axis /= s
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


def draw_obstacle(server: Any, name: str, obstacle: Any) -> Any:
    """One obstacle as a translucent solid: any obstacle object (box, sphere, capsule, plane,
    mesh: whatever its ``triangles()`` returns) or its task-file mapping."""
    if isinstance(obstacle, dict):
        from vitruvian.posture.tasks import obstacle_from_dict

        obstacle = obstacle_from_dict(obstacle)
    vertices, faces = obstacle.triangles()
    faces = np.asarray(faces)
    plane = obstacle.type == "plane"
    return server.scene.add_mesh_simple(name, np.asarray(vertices, dtype=np.float32),
                                        faces.astype(np.uint32), color=OBSTACLE_RGB,
                                        opacity=0.45 if plane else 0.85,
                                        flat_shading=obstacle.type in ("box", "mesh"),
                                        side="double" if plane else "front")


def draw_seat(server: Any, model: Model, q: np.ndarray) -> list[Any]:
    """A seat under a seated body (visual only, not an obstacle): cushion under the seat
    contact point, backrest behind the back contact point."""
    from vitruvian.kinematics import landmark_positions

    if not (model.has_landmark("seat_contact") and model.has_landmark("back_contact")):
        return []
    points = landmark_positions(model, q)
    seat, back = np.asarray(points["seat_contact"]), np.asarray(points["back_contact"])
    if seat[2] < 0.25:                    # on the floor: no seat
        return []
    if "right_hip" in points and "right_knee" in points:
        thigh = np.asarray(points["right_knee"]) - np.asarray(points["right_hip"])
        if thigh[2] < -0.7 * np.linalg.norm(thigh):      # thighs hanging down: standing
            return []
    rgb = (70, 76, 88)
    cushion = server.scene.add_box("/props/seat", color=rgb, dimensions=(0.50, 0.52, 0.08),
                                   position=(seat[0] + 0.12, seat[1], seat[2] - 0.04))
    column = server.scene.add_box("/props/seat_column", color=(150, 155, 165),
                                  dimensions=(0.06, 0.06, max(seat[2] - 0.08, 0.01)),
                                  position=(seat[0] + 0.12, seat[1], (seat[2] - 0.08) / 2))
    rest = server.scene.add_box("/props/backrest", color=rgb, dimensions=(0.07, 0.50, 0.58),
                                position=(min(back[0], seat[0]) - 0.06, seat[1],
                                          seat[2] + 0.30),
                                wxyz=(np.cos(-0.09), 0.0, np.sin(-0.09), 0.0))
    return [cushion, column, rest]


DragCallback = Callable[[str, tuple[float, float, float]], None]
TurnCallback = Callable[[str, np.ndarray], None]
ClickCallback = Callable[[np.ndarray, np.ndarray], None]


class Scene:
    """Everything the viewer draws, in one viser server.

    Args:
        server: The viser server (its ``scene``; the GUI belongs to the panel).
        model: The body drawn at first.
        q: Its posture (n_dof,) [rad or m].
        body_source: ``"skin"`` (the anthropometric skin when available) or ``"capsules"``.
        shadows: Cast shadows.
        on_drag: ``on_drag(key, position)`` when hot point ``key``'s gizmo is dragged [m].
        on_turn: ``on_turn(key, R_world_gizmo)`` when orientation gizmo ``key`` is turned.
        on_click: ``on_click(ray_origin, unit ray_direction)`` when the body is clicked.
    """

    def __init__(self, server: Any, model: Model, q: np.ndarray, *, body_source: str = "skin",
                 shadows: bool = True, on_drag: DragCallback, on_turn: TurnCallback,
                 on_click: ClickCallback) -> None:
        self.server = server
        self.body_source = body_source
        self._on_drag, self._on_turn, self._on_click = on_drag, on_turn, on_click
        server.scene.set_up_direction("+z")
        server.scene.configure_default_lights(enabled=True, cast_shadow=bool(shadows))
        draw_floor(server)
        self._obstacles: list[Any] = []
        self._props: list[Any] = []
        self._gizmos: dict[str, Any] = {}
        self._markers: dict[str, Any] = {}
        self._links: dict[str, Any] = {}
        self._orient_gizmos: dict[str, Any] = {}
        self._motion_paths: list[Any] = []
        self._layers: dict[str, Layer] = {}
        self._body = self._new_body(model, q, style="textured")

    # ---------------------------------------------------------------- the avatar
    @property
    def body(self) -> BodyView:
        """The avatar (style, colours, overlays: see :class:`~.body.BodyView`)."""
        return self._body

    def _new_body(self, model: Model, q: np.ndarray, *, style: Any) -> BodyView:
        body = BodyView(self.server, model, q, style=style,
                        mesh=body_mesh(model, prefer=self.body_source))  # type: ignore[arg-type]
        body.on_click(self._clicked)
        return body

    def set_body(self, model: Model, q: np.ndarray, free: np.ndarray) -> None:
        """Show ``model`` (a new mesh only when its anthropometry differs from the body
        shown); ``free`` are the DOFs whose discomfort is coloured."""
        body = self._body
        if body.model is not model and body.model.anthropometry != model.anthropometry:
            style = body.style
            body.remove()
            self._body = body = self._new_body(model, q, style=style)
        else:
            body.model = model
        body.free = free

    def _clicked(self, event: Any) -> None:
        origin = np.asarray(event.ray_origin, float)
        direction = np.asarray(event.ray_direction, float)
        self._on_click(origin, direction / np.linalg.norm(direction))

    # ---------------------------------------------------------------- postures and layers
    @property
    def layers(self) -> Mapping[str, Layer]:
        """The layers shown, by name (a copy)."""
        return dict(self._layers)

    def add_layer(self, name: str, layer: Layer, model: Model, q: np.ndarray) -> None:
        """Show ``layer`` at ``(model, q)`` and with every later posture; a layer of the same
        name is removed first."""
        self.remove_layer(name)
        self._layers[name] = layer
        layer.update(model, q)

    def remove_layer(self, name: str) -> None:
        layer = self._layers.pop(name, None)
        if layer is not None:
            layer.remove()

    def show_posture(self, model: Model, q: np.ndarray, *, body: bool = True) -> None:
        """Re-pose the avatar (unless ``body`` is False) and every layer at ``q``, then send."""
        if body:
            self._body.update(q)
        for layer in list(self._layers.values()):
            layer.update(model, q)
        self.server.flush()

    # ---------------------------------------------------------------- the task
    def show_task(self, model: Model, task: Any, targets: Mapping[str, Any],
                  q: np.ndarray) -> None:
        """Draw the task's obstacles and seat, a gizmo and marker per hot point in
        ``targets`` ([m]) and a rotation gizmo per orientation (at the segment's pose at q)."""
        server = self.server
        for h in self._obstacles:
            h.remove()
        self._obstacles = [draw_obstacle(server, f"/obstacles/{k}", obstacle)
                           for k, obstacle in enumerate(task.problem.obstacles)]
        for h in self._props:
            h.remove()
        self._props = draw_seat(server, model, task.problem.q_initial)
        for key in list(self._gizmos):
            if key not in targets:
                for store in (self._gizmos, self._markers, self._links):
                    handle = store.pop(key, None)
                    if handle is not None:
                        handle.remove()
        for key, where in targets.items():
            where = as_vector3(where, f"hot point {key!r}")
            if key not in self._gizmos:
                gizmo = server.scene.add_transform_controls(
                    f"/hot/{key}", scale=0.16, line_width=2.5, disable_rotations=True,
                    depth_test=False, position=where)
                gizmo.on_update(self._make_drag(key))
                self._gizmos[key] = gizmo
                self._markers[key] = server.scene.add_icosphere(
                    f"/hot_marker/{key}", radius=0.012, color=OK_RGB, position=where,
                    cast_shadow=False)
            else:
                self._gizmos[key].position = where
                self._markers[key].position = where
        orientations = {str(o.key): o for o in task.problem.orientations}
        for key in list(self._orient_gizmos):
            if key not in orientations:
                self._orient_gizmos.pop(key).remove()
        poses = segment_poses(model, q)
        for key, o in orientations.items():
            if key in self._orient_gizmos:
                continue
            T = np.asarray(poses[o.segment])
            gizmo = server.scene.add_transform_controls(
                f"/orient/{key}", scale=0.12, disable_axes=True, disable_sliders=True,
                depth_test=False, position=tuple(T[:3, 3]),
                wxyz=quaternion_from_matrix(T[:3, :3]))
            gizmo.on_update(self._make_turn(key))
            self._orient_gizmos[key] = gizmo

    def _make_drag(self, key: str) -> Callable[[Any], None]:
        def on_update(event: Any) -> None:
            where = as_vector3(event.target.position, f"hot point {key!r}")
            marker = self._markers.get(key)
            if marker is not None:
                marker.position = where
            self._on_drag(key, where)
        return on_update

    def _make_turn(self, key: str) -> Callable[[Any], None]:
        def on_update(event: Any) -> None:
            self._on_turn(key, matrix_of_wxyz(event.target.wxyz))
        return on_update

    def move_hot_point(self, key: str, where: Any) -> None:
        """Put hot point ``key``'s gizmo and marker at ``where`` [m]."""
        where = as_vector3(where, f"hot point {key!r}")
        for store in (self._gizmos, self._markers):
            handle = store.get(key)
            if handle is not None:
                handle.position = where

    def show_reach(self, misses: Mapping[str, tuple[np.ndarray, np.ndarray] | None]) -> None:
        """Colour each hot point's marker: green when reached (``None``), else red with a line
        from the point that should reach it to the hot point ([m], world)."""
        for key, miss in misses.items():
            marker = self._markers.get(key)
            if marker is None:
                continue
            marker.color = OK_RGB if miss is None else BAD_RGB
            link = self._links.get(key)
            if miss is None:
                if link is not None:
                    self._links.pop(key).remove()
                continue
            pts = np.array([[miss[0], miss[1]]], dtype=np.float32)
            if link is None:
                self._links[key] = self.server.scene.add_line_segments(
                    f"/hot_link/{key}", pts, colors=BAD_RGB, thickness=3.0,
                    thickness_units="screen")
            else:
                link.points = pts

    def show_motion_paths(self, paths: Mapping[str, np.ndarray]) -> None:
        """A motion's end-effector paths ((n, 3) points each, world [m]) as thin lines,
        replacing any shown."""
        for handle in self._motion_paths:
            handle.remove()
        self._motion_paths = []
        for key, track in paths.items():
            pts = np.stack([track[:-1], track[1:]], axis=1).astype(np.float32)
            self._motion_paths.append(self.server.scene.add_line_segments(
                f"/motion/path/{key}", pts, colors=PATH_RGB, thickness=3.0,
                thickness_units="screen"))

    @staticmethod
    def set_default_camera(client: Any) -> None:
        """Point a newly connected client's camera at the workplace."""
        client.camera.up_direction = (0.0, 0.0, 1.0)
        client.camera.position = (1.75, -1.55, 1.55)
        client.camera.look_at = (0.35, -0.05, 0.85)
        client.camera.fov = np.deg2rad(50.0)


def matrix_of_wxyz(wxyz: Any) -> np.ndarray:
    """The rotation matrix (3, 3) of a gizmo's unit quaternion (w, x, y, z)."""
    return np.asarray(matrix_from_quaternion(np.asarray(wxyz, float)), float)

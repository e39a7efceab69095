"""The control panel: live status and measures, hot points, task editing, files."""

from __future__ import annotations

import html
import json
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from vitruvian.errors import InputError, VitruvianError
from vitruvian.geometry import as_vector3
from vitruvian.posture.taskfile import Task
from vitruvian.viewer.session import Frame, posture_task_data

# Assigning a viser GUI handle's `.value` carries `# type: ignore[misc]`: viser 1.1 defines
# the property's setter apart from its getter, so type checkers read it as read-only.
if TYPE_CHECKING:  # pragma: no cover
    from vitruvian.viewer.body import BodyStyle
    from vitruvian.viewer.controls import ViewerControls

MEASURES = ("discomfort", "joint_displacement", "effort", "delta_potential_energy", "vision")
_LABELS = {"discomfort": "discomfort", "joint_displacement": "joint displacement",
           "effort": "effort", "delta_potential_energy": "Δ potential energy",
           "vision": "vision"}



def field_path(app: Any, value: str, what: str) -> Path:
    """A path typed into the page, resolved below the folder the server was started in
    (``app.root``); anything outside it (``..``, absolute paths elsewhere, symbolic links
    leading out) is refused, so the page cannot read the rest of the machine."""
    root = Path(getattr(app, "root", None) or Path.cwd()).resolve()
    text = str(value).strip()
    if not text or "\x00" in text:
        raise InputError(f"{what}: give a file name below {str(root)!r}.")
    path = (root / text).resolve()
    if not path.is_relative_to(root):
        raise InputError(f"{what} {text!r} is outside the folder the viewer was started in "
                         f"({str(root)!r}); the page reads only files below it.")
    return path


def obstacle_position(spec: dict[str, Any]) -> tuple[float, float, float]:
    """Where the panel shows an obstacle of a task file [m]: a sphere's or box's centre, a
    plane's point, a capsule's midpoint, a mesh's placement translation (origin if none)."""
    kind = spec.get("type")
    if kind == "capsule" and spec.get("a") is not None and spec.get("b") is not None:
        mid = (np.asarray(spec["a"], float) + np.asarray(spec["b"], float)) / 2
        return (float(mid[0]), float(mid[1]), float(mid[2]))
    if kind == "mesh":
        transform = spec.get("transform")
        if isinstance(transform, dict) and transform.get("translation") is not None:
            where = transform["translation"]
        elif isinstance(transform, list | tuple) and len(transform) == 4:
            where = [row[3] for row in transform[:3]]
        else:
            where = (0.0, 0.0, 0.0)
    else:
        where = spec.get("point" if kind == "plane" else "center") or (0.0, 0.0, 0.0)
    return (float(where[0]), float(where[1]), float(where[2]))


def move_obstacle(spec: dict[str, Any], position: Any) -> None:
    """Move an obstacle of a task file (in place) so that :func:`obstacle_position` is
    ``position`` [m]: a capsule's two ends shift together, a mesh's placement translation
    changes (its rotation kept)."""
    target = [float(v) for v in position]
    kind = spec.get("type")
    if kind == "capsule":
        shift = np.asarray(target) - np.asarray(obstacle_position(spec))
        for end in ("a", "b"):
            spec[end] = [float(v) for v in np.asarray(spec[end], float) + shift]
    elif kind == "mesh":
        transform = spec.get("transform")
        if isinstance(transform, list | tuple) and len(transform) == 4:
            rows = [list(map(float, row)) for row in transform]
            for axis in range(3):
                rows[axis][3] = target[axis]
            spec["transform"] = rows
        elif isinstance(transform, dict):
            spec["transform"] = {**transform, "translation": target}
        else:
            spec["transform"] = {"translation": target}
    else:
        spec["point" if kind == "plane" else "center"] = target

class Panel:
    """The GUI of a viewer (shared by every tab), written against
    :class:`~.controls.ViewerControls`.

    The controller tells it what changed through the public methods below
    (:meth:`task_changed`, :meth:`hot_point_moved`, :meth:`envelope_changed`, ...)."""

    def __init__(self, app: ViewerControls) -> None:
        self.app = app
        gui = app.server.gui
        self._lock = threading.RLock()
        self._last_refresh = 0.0
        gui.add_markdown("**vitruvian** · hot-point posture prediction", order=0)
        self.status = gui.add_html('<div id="vt-status" data-status="starting">starting…</div>',
                                   order=1)
        self.error_box = gui.add_html("", order=2)
        tabs = gui.add_tab_group(order=3)
        self._hot_tab = tabs.add_tab("Hot points", icon=None)
        self._measure_tab = tabs.add_tab("Measures")
        self._task_tab = tabs.add_tab("Task")
        self._view_tab = tabs.add_tab("View")
        self._workspace_tab = tabs.add_tab("Workspace")
        self._motion_tab = tabs.add_tab("Motion")
        self._ergonomics_tab = tabs.add_tab("Ergonomics")
        self._file_tab = tabs.add_tab("Files")
        self._hot_widgets: dict[str, Any] = {}
        self._hot_container: Any = None
        self._obstacle_container: Any = None
        self._build_hot_tab()
        self._build_measure_tab()
        self._build_task_tab()
        self._build_view_tab()
        from vitruvian.viewer.tabs import MotionTab, WorkspaceTab

        self.workspace = WorkspaceTab(app, self._workspace_tab, self._guard)
        self.motion = MotionTab(app, self._motion_tab, self._guard)
        from vitruvian.viewer.assessment import AssessmentTab

        self.ergonomics = AssessmentTab(app, self._ergonomics_tab, self._guard)
        self._build_file_tab()
        self.task_changed(app.task)

    # ---------------------------------------------------------------- messages
    def show_error(self, message: str) -> None:
        self.error_box.content = (
            '<div id="vt-error" style="background:#fdecea;color:#8a1c12;border-radius:6px;'
            'padding:6px 8px;font-size:0.82em">⚠ ' + html.escape(message) + '</div>')
        for client in self.app.server.get_clients().values():
            client.add_notification("vitruvian", message, color="red", auto_close_seconds=6.0)

    def clear_error(self) -> None:
        self.error_box.content = ""

    def _guard(self, action):
        """Run a page action; a bad value becomes a message in the page, never a crash."""
        def run(event: Any = None) -> None:
            try:
                action(event)
                self.clear_error()
            except (VitruvianError, ValueError, KeyError, TypeError, OSError) as err:
                self.app.error(str(err))
        return run

    # ---------------------------------------------------------------- hot points
    def _build_hot_tab(self) -> None:
        gui, app = self.app.server.gui, self.app
        with self._hot_tab:
            self.landmark = gui.add_dropdown("Landmark", options=list(app.model.landmark_names),
                                             initial_value="right_index_tip")
            add = gui.add_button("Make hot point", hint="Or click on the body.")
            add.on_click(self._guard(lambda e: app.add_hot_point(self.landmark.value)))
            self.mode = gui.add_dropdown("IK", options=["advanced (optimised)",
                                                        "standard (least squares)"],
                                         initial_value="advanced (optimised)")

            @self.mode.on_update
            def _(event: Any) -> None:
                app.set_ik_mode("standard" if self.mode.value.startswith("standard")
                                else "advanced")
            self.orient_right = gui.add_checkbox("Orient right hand", False,
                                                 hint="A rotation gizmo aims the fingers.")
            self.orient_left = gui.add_checkbox("Orient left hand", False)
            self.orient_right.on_update(self._guard(
                lambda e: app.set_orientation("right_hand", self.orient_right.value)))
            self.orient_left.on_update(self._guard(
                lambda e: app.set_orientation("left_hand", self.orient_left.value)))

    def select_landmark(self, name: str) -> None:
        self.landmark.value = name  # type: ignore[misc]

    def _rebuild_hot_points(self) -> None:
        gui, app = self.app.server.gui, self.app
        if self._hot_container is not None:
            self._hot_container.remove()
        self._hot_widgets = {}
        with self._hot_tab:
            self._hot_container = gui.add_folder("Hot points", expand_by_default=True)
        with self._hot_container:
            for key, where in app.targets.items():
                vec = gui.add_vector3(f"{key} [m]", initial_value=_rounded(where),
                                      step=0.005)
                vec.on_update(self._make_set(key, vec))
                remove = gui.add_button(f"Remove {key}", color="gray")
                remove.on_click(self._guard(lambda e, k=key: app.remove_hot_point(k)))
                self._hot_widgets[key] = vec

    def _make_set(self, key: str, vec: Any):
        def on_update(event: Any) -> None:
            value = tuple(float(x) for x in vec.value)
            current = self.app.targets.get(key)
            if current is not None and np.allclose(value, current, atol=1e-6):
                return                     # our own echo of a gizmo drag
            self._guard(lambda e: self.app.set_hot_point(key, value))()
        return on_update

    def hot_point_moved(self, key: str, where: tuple[float, float, float]) -> None:
        vec = self._hot_widgets.get(key)
        if vec is not None:
            vec.value = _rounded(where)

    # ---------------------------------------------------------------- measures
    def _build_measure_tab(self) -> None:
        gui = self.app.server.gui
        with self._measure_tab:
            self.measure_table = gui.add_html("")
            gui.add_markdown("Weights of the optimised measures (0 = not optimised):")
            self.weights = {name: gui.add_slider(_LABELS[name], min=0.0, max=5.0, step=0.1,
                                                 initial_value=0.0) for name in MEASURES}
            apply = gui.add_button("Apply weights")
            apply.on_click(self._guard(self._apply_weights))

    def _apply_weights(self, event: Any) -> None:
        weights = {k: float(s.value) for k, s in self.weights.items() if s.value > 0}
        if not weights:
            raise InputError("give at least one measure a weight above 0 (e.g. discomfort 1).")
        self.app.edit_task(lambda data: data.__setitem__("measures", weights))

    def _measure_html(self) -> str:
        frame = self.app.last
        optimised = self.app.task.spec.measures
        rows = []
        for name in MEASURES:
            value = frame.measures.get(name) if frame is not None else None
            shown = "–" if value is None else f"{value:.4g}"
            weight = optimised.get(name)
            mark = (f"<b style='color:#266eb4'>optimised ×{weight:g}</b>" if weight
                    else "<span style='color:#999'>—</span>")
            rows.append(f"<tr><td>{_LABELS[name]}</td><td style='text-align:right' "
                        f"id='vt-measure-{name}'>{shown}</td><td style='text-align:right'>"
                        f"{mark}</td></tr>")
        return ("<table id='vt-measures' style='width:100%;font-size:0.82em'>" + "".join(rows)
                + "</table>")

    # ---------------------------------------------------------------- task
    def _build_task_tab(self) -> None:
        gui, app = self.app.server.gui, self.app
        with self._task_tab:
            with gui.add_folder("Body"):
                self.sex = gui.add_dropdown("Sex", options=["male", "female"],
                                            initial_value="male")
                self.percentile = gui.add_number("Percentile", 50.0, min=1.0, max=99.0,
                                                 step=1.0)
                self.stature = gui.add_number("Stature [m] (0 = pct)", 0.0, min=0.0, max=2.5,
                                              step=0.01)
                self.mass = gui.add_number("Mass [kg] (0 = pct)", 0.0, min=0.0, max=250.0,
                                           step=0.5)
                gui.add_button("Apply body").on_click(self._guard(self._apply_body))
            with gui.add_folder("Free DOF groups", expand_by_default=False):
                self.groups = {g: gui.add_checkbox(g, False) for g in app.model.group_names}
                gui.add_button("Apply free groups").on_click(self._guard(self._apply_groups))
            self.self_collision = gui.add_checkbox("Self-collision", False)
            self.self_collision.on_update(self._guard(lambda e: app.edit_task(
                lambda d: d.__setitem__("self_collision", bool(self.self_collision.value)))))
            with gui.add_folder("Obstacles"):
                self.obstacle_type = gui.add_dropdown("Type", options=["box", "sphere",
                                                                       "plane"],
                                                      initial_value="box")
                self.obstacle_center = gui.add_vector3("Centre [m]", (0.6, -0.4, 0.9),
                                                       step=0.01)
                self.obstacle_size = gui.add_vector3("Size [m] / radius", (0.2, 0.2, 0.2),
                                                     step=0.01)
                gui.add_button("Add obstacle").on_click(self._guard(self._add_obstacle))
            self._obstacle_anchor = self._task_tab

    def _apply_body(self, event: Any) -> None:
        human: dict[str, Any] = {"sex": self.sex.value}
        if self.stature.value > 0 or self.mass.value > 0:
            if self.stature.value > 0:
                human["stature"] = float(self.stature.value)
            if self.mass.value > 0:
                human["mass"] = float(self.mass.value)
        else:
            human["percentile"] = float(self.percentile.value)
        self.app.edit_task(lambda d: d.__setitem__("human", human))

    def _apply_groups(self, event: Any) -> None:
        free = [g for g, box in self.groups.items() if box.value]
        if not free:
            raise InputError("choose at least one free DOF group (e.g. spine and right_arm).")
        self.app.edit_task(lambda d: d.__setitem__("free", free))

    def _add_obstacle(self, event: Any) -> None:
        kind = self.obstacle_type.value
        c = [float(x) for x in self.obstacle_center.value]
        s = [float(x) for x in self.obstacle_size.value]
        spec: dict[str, Any]
        if kind == "box":
            spec = {"type": "box", "center": c, "size": s}
        elif kind == "sphere":
            spec = {"type": "sphere", "center": c, "radius": s[0]}
        else:
            spec = {"type": "plane", "point": c, "normal": s}
        self.app.edit_task(lambda d: d.setdefault("obstacles", []).append(spec))

    def _rebuild_obstacles(self, task: Task) -> None:
        gui, app = self.app.server.gui, self.app
        if self._obstacle_container is not None:
            self._obstacle_container.remove()
        with self._task_tab:
            self._obstacle_container = gui.add_folder("Obstacles in the task")
        with self._obstacle_container:
            if not task.spec.obstacles:
                gui.add_markdown("_none_")
            for k, o in enumerate(task.spec.obstacles):
                where = obstacle_position(o.fields())
                vec = gui.add_vector3(f"{k}: {o.type} [m]", where, step=0.01)
                vec.on_update(self._guard(lambda e, k=k, vec=vec: self._move_obstacle(k, vec)))
                gui.add_button(f"Remove obstacle {k}", color="gray").on_click(self._guard(
                    lambda e, k=k: app.edit_task(lambda d: d["obstacles"].pop(k))))

    def _move_obstacle(self, k: int, vec: Any) -> None:
        value = [float(x) for x in vec.value]

        self.app.edit_task(lambda data: move_obstacle(data["obstacles"][k], value))

    # ---------------------------------------------------------------- view
    def _build_view_tab(self) -> None:
        gui, app = self.app.server.gui, self.app
        with self._view_tab:
            styles: tuple[BodyStyle, ...] = ("textured", "solid", "wireframe")
            self.style = gui.add_dropdown("Body", options=styles, initial_value="textured")
            self.style.on_update(lambda e: app.body.set_style(self.style.value))
            self.colours = gui.add_checkbox("Discomfort colours", True,
                                            hint="Green comfortable → red at a joint limit.")
            self.colours.on_update(lambda e: app.body.set_discomfort_colours(self.colours.value))
            self.skeleton = gui.add_checkbox("Skeleton", False)
            self.skeleton.on_update(lambda e: app.body.set_skeleton(self.skeleton.value))
            self.landmarks = gui.add_checkbox("Landmarks", False)
            self.landmarks.on_update(lambda e: app.body.set_landmarks(self.landmarks.value))
            gui.add_markdown(f"Body mesh: {app.body.mesh.source}")

    # ---------------------------------------------------------------- files
    def _build_file_tab(self) -> None:
        gui = self.app.server.gui
        with self._file_tab:
            self.path = gui.add_text("Task file", initial_value="examples/tasks/"
                                                                "steering_wheel.yaml")
            gui.add_button("Load task file").on_click(self._guard(self._load_path))
            upload = gui.add_upload_button("Upload task (.yaml/.json)")
            upload.on_upload(self._guard(lambda e: self._load_upload(upload)))
            gui.add_button("Save task").on_click(self._guard(self._save_task))
            gui.add_markdown("Export the current posture:")
            gui.add_button("Posture JSON").on_click(self._guard(self._export_json))
            gui.add_button("glTF (.glb)").on_click(self._guard(self._export_glb))
            gui.add_button("Picture (PNG)").on_click(self._guard(self._export_png))
            self.saved = gui.add_markdown("")

    def _load_path(self, event: Any) -> None:
        from vitruvian.posture.taskfile import read_task_data

        path = field_path(self.app, self.path.value, "task file")
        data = posture_task_data(read_task_data(path), f"task file {str(path)!r}")
        if not isinstance(data, dict):
            raise InputError(f"task file {str(path)!r}: expected a mapping of task fields.")
        self.app.load_task(data, base=path.parent)

    def _load_upload(self, upload: Any) -> None:
        file = upload.value
        if len(file.content) > 16 * 2**20 or b"\x00" in file.content:
            raise InputError(f"uploaded task {file.name!r} is binary or larger than 16 MB.")
        text = file.content.decode("utf-8", errors="replace")
        try:
            data = json.loads(text) if file.name.lower().endswith(".json") else \
                yaml.safe_load(text)
        except (json.JSONDecodeError, yaml.YAMLError) as err:
            raise InputError(f"uploaded task {file.name!r} is not valid: "
                             f"{str(err).splitlines()[0]}") from err
        if not isinstance(data, dict):
            raise InputError(f"uploaded task {file.name!r}: expected a mapping of task fields.")
        self.app.load_task(posture_task_data(data, f"uploaded task {file.name!r}"))

    def _deliver(self, event: Any, name: str, content: bytes) -> None:
        out = self.app.output
        out.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(content)
        self.saved.content = f"Saved `{out / name}`"
        client = getattr(event, "client", None)
        if client is not None:
            client.send_file_download(name, content)

    def _save_task(self, event: Any) -> None:
        data = self.app.task_file_data()
        self._deliver(event, "task.yaml", yaml.safe_dump(data, sort_keys=False).encode())

    def _export_json(self, event: Any) -> None:
        from vitruvian.io.posture_file import posture_to_dict
        from vitruvian.model import State

        frame = self.app.last
        extra = {"status": frame.status, "measures": frame.measures} if frame else {}
        data = posture_to_dict(self.app.model, State(self.app.q), **extra)
        self._deliver(event, "posture.json", json.dumps(data, indent=2, default=float).encode())

    def _export_glb(self, event: Any) -> None:
        from vitruvian.io.gltf import write_glb

        skin = _skin_or_error(self.app)
        path = self.app.output / "posture.glb"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_glb(path, self.app.model, skin, self.app.q)
        self._deliver(event, "posture.glb", path.read_bytes())

    def _export_png(self, event: Any) -> None:
        from vitruvian.skin import render_posture

        skin = _skin_or_error(self.app)
        picture = render_posture(self.app.model, self.app.q, skin=skin, view="iso")
        path = self.app.output / "posture.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        picture.save(path)
        self._deliver(event, "posture.png", path.read_bytes())

    # ---------------------------------------------------------------- refresh
    def task_changed(self, task: Task) -> None:
        with self._lock:
            self._rebuild_hot_points()
            self._rebuild_obstacles(task)
            human = task.spec.human
            self.sex.value = human.sex  # type: ignore[misc]
            if human.percentile is not None:
                self.percentile.value = float(human.percentile)  # type: ignore[misc]
            self.stature.value = float(human.stature or 0.0)  # type: ignore[misc]
            self.mass.value = float(human.mass or 0.0)  # type: ignore[misc]
            free = set(task.spec.free or task.model.group_names)
            for g, box in self.groups.items():
                box.value = g in free  # type: ignore[misc]
            self.self_collision.value = bool(task.spec.self_collision)  # type: ignore[misc]
            for name, slider in self.weights.items():
                slider.value = float(task.spec.measures.get(name, 0.0))  # type: ignore[misc]
            segments = {o.segment for o in task.spec.orientations}
            self.orient_right.value = "right_hand" in segments  # type: ignore[misc]
            self.orient_left.value = "left_hand" in segments  # type: ignore[misc]
        self.refresh(force=True)

    def envelope_changed(self) -> None:
        """The reach envelope was shown, hidden or rebuilt."""
        self.workspace.envelope_changed()

    def zones_changed(self) -> None:
        """A zone volume was loaded or removed."""
        self.workspace.zones_changed()

    def motion_changed(self) -> None:
        """A motion was loaded."""
        self.motion.motion_changed()

    def body_changed(self) -> None:
        """The task's body changed while a motion is loaded."""
        self.motion.body_changed()

    def refresh(self, force: bool = False) -> None:
        with self._lock:
            frame = self.app.last
            self.status.content = status_html(frame, self.app.rate(), self.app.compiled,
                                              dict(self.app.task.spec.measures))
            self.measure_table.content = self._measure_html()
            self._last_refresh = time.perf_counter()


def status_html(frame: Frame | None, rate: float, compiled: bool,
                optimised: dict[str, float] | None = None) -> str:
    if frame is None:
        return '<div id="vt-status" data-status="starting">starting…</div>'
    colour = "#1f8a4c" if frame.ok else "#c0392b"
    label = {"converged": "converged", "acceptable": "acceptable",
             "infeasible": "unreachable — reaching as far as possible",
             "unreachable": "unreachable — reaching as far as possible",
             "standard ik": "standard IK"}.get(frame.status, frame.status)
    errors = "".join(
        f"<tr><td>{html.escape(k)}</td><td style='text-align:right'>"
        f"{e * 1000:.1f} mm</td></tr>" for k, e in frame.target_errors.items())
    fast = "compiled SQP" if compiled else "IPOPT (compiling SQP…)"
    return (f'<div id="vt-status" data-status="{html.escape(frame.status)}" '
            f'style="font-size:0.85em;line-height:1.5">'
            f'<div style="font-weight:600;color:{colour}" id="vt-status-text">● '
            f'{html.escape(label)}</div>'
            f'<div>solve <b id="vt-solve-ms">{frame.solve_time * 1000:.1f}</b> ms · '
            f'<b id="vt-rate">{rate:.0f}</b> postures/s · {html.escape(frame.solver)} '
            f'<span style="color:#888">({fast})</span></div>'
            f'<table style="width:100%;font-size:0.95em" id="vt-errors">'
            f'<tr><td style="color:#888">target</td><td style="color:#888;text-align:right">'
            f'error</td></tr>{errors}</table>{_measures_html(frame, optimised or {})}</div>')


_SHORT = {"discomfort": "discomfort", "joint_displacement": "displacement", "effort": "effort",
          "delta_potential_energy": "ΔPE [J²]", "vision": "vision"}


def _measures_html(frame: Frame, optimised: dict[str, float]) -> str:
    cells = []
    for name, label in _SHORT.items():
        value = frame.measures.get(name)
        if value is None:
            continue
        style = "font-weight:600;color:#266eb4" if name in optimised else "color:#555"
        cells.append(f"<tr><td style='{style}'>{label}{' ★' if name in optimised else ''}"
                     f"</td><td style='text-align:right;{style}' id='vt-live-{name}'>"
                     f"{value:.4g}</td></tr>")
    return ("<table id='vt-live-measures' style='width:100%;font-size:0.95em;"
            "border-top:1px solid #eee;margin-top:2px'>" + "".join(cells) + "</table>")


def _rounded(where: Any) -> tuple[float, float, float]:
    """A hot point as the panel shows it: to 0.1 mm [m]."""
    x, y, z = as_vector3(where, "hot point")
    return round(x, 4), round(y, 4), round(z, 4)


def _skin_or_error(app: ViewerControls) -> Any:
    try:
        from vitruvian.skin import build_skin

        return build_skin(app.model, cache=True)
    except ImportError as err:
        raise InputError(f"this export needs the skin ({err}); install vitruvian[skin].") from err


__all__ = ["Panel", "field_path", "move_obstacle", "obstacle_position", "status_html"]

"""``vitruvian render`` and ``vitruvian export gltf|obj|stl``: pictures and meshes of the skin."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from vitruvian.cli.export import export_app
from vitruvian.cli.options import Mass, ModelFile, Percentile, Sex, Stature, build_model
from vitruvian.errors import InputError

#: Largest picture side [px] (a 8192 × 8192 RGBA picture takes 256 MB).
MAX_PIXELS = 8192

ViewOption = Annotated[str, typer.Option("--view", help="Camera: front, side, top or iso.")]
StyleOption = Annotated[str, typer.Option("--style", help="solid, wireframe or textured.")]
SkinningOption = Annotated[str, typer.Option(
    "--skinning", help="Deformation: dqs (dual quaternion) or lbs (linear blend).")]
PostureOption = Annotated[Path | None, typer.Option(
    "--posture", exists=True, dir_okay=False,
    help='A posture JSON ({"joints": {dof: rad}}); default the neutral posture.')]


def _check_choice(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise InputError(f"{name} {value!r} is not known; choose one of {', '.join(allowed)}.")
    return value


def _skin(model):
    from vitruvian.skin import build_skin

    return build_skin(model, cache=True)


def render_command(
    posture: Annotated[Path, typer.Argument(exists=True, dir_okay=False,
                                            help="Posture JSON file.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output .png file.")] = Path(
        "picture.png"),
    view: ViewOption = "iso", style: StyleOption = "solid",
    scene: Annotated[Path | None, typer.Option(
        "--scene", exists=True, dir_okay=False,
        help="A task YAML: its targets (spheres) and obstacles are drawn.")] = None,
    width: Annotated[int, typer.Option("--width", help="Width [px], 16–8192.")] = 1280,
    height: Annotated[int, typer.Option("--height", help="Height [px], 16–8192.")] = 720,
    skinning: SkinningOption = "dqs",
    floor: Annotated[bool, typer.Option("--floor/--no-floor", help="Draw the floor grid.")] = True,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Render POSTURE offscreen (no GPU or display) to a PNG picture.

    The skin is generated for the body options (or --model) and cached in
    ~/.cache/vitruvian (override with $VITRUVIAN_CACHE).

    Example: vitruvian render examples/postures/cockpit.json -o out/cockpit.png --view iso
    --style textured --scene examples/postures/cockpit_scene.yaml
    """
    from vitruvian.io import read_posture
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.render.raster import STYLES, VIEWS
    from vitruvian.skin import render_posture

    _check_choice("--view", view, VIEWS)
    _check_choice("--style", style, STYLES)
    _check_choice("--skinning", skinning, ("dqs", "lbs"))
    for option, value in (("--width", width), ("--height", height)):
        if not 16 <= value <= MAX_PIXELS:
            raise InputError(f"{option} {value} is outside the allowed range 16–{MAX_PIXELS} "
                             "px.")
    check_outputs({"-o": output}, inputs=(posture, scene, model_file))
    model = build_model(sex, percentile, stature, mass, model_file)
    state = read_posture(model, posture)
    if scene is not None:
        from vitruvian.skin.scene import read_scene

        read_scene(scene)            # a bad scene fails before the skin is built
    picture = render_posture(model, state, skin=_skin(model), view=view, style=style,
                             width=width, height=height, scene=scene, method=skinning,
                             floor=floor)
    with atomic_path(output) as temporary:
        picture.save(temporary)
    path = output
    typer.echo(f"wrote {path} ({width}×{height}, {view}, {style})")


def export_gltf(
    path: Annotated[Path, typer.Argument(help="Output .glb file.")],
    posture: PostureOption = None,
    motion: Annotated[Path | None, typer.Option(
        "--motion", exists=True, dir_okay=False,
        help="A motion JSON (from 'vitruvian motion', or {\"fps\": 30, \"frames\": "
             "[{\"joints\": {...}}]}): exported as an animation, one keyframe per frame at "
             "its time in seconds. A file of 'vitruvian motion' records its body, which is used "
             "unless body options are given.")] = None,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Write the avatar as binary glTF 2.0: skeleton nodes, skinned mesh, material and the
    posture (or an animation), for Blender, three.js and other tools.

    With --motion the file has one animation ("motion"): LINEAR rotation (and, where they
    move, translation) channels per skeleton node, keyed at the motion's frame times.
    A motion of 'vitruvian motion' carries the body it was predicted for, used unless body
    options are given; they are checked against its landmarks (exit 2 when they differ).

    Example: vitruvian export gltf out/avatar.glb --posture examples/postures/cockpit.json

    Example: vitruvian export gltf out/reach.glb --motion out/reach.json
    """
    from vitruvian.io import read_posture
    from vitruvian.io.atomic import check_outputs
    from vitruvian.io.gltf import read_motion, write_glb

    check_outputs({"PATH": path}, inputs=(posture, motion, model_file))
    if posture is not None and motion is not None:
        raise InputError(f"--posture {str(posture)!r} and --motion {str(motion)!r} cannot be "
                         f"combined: the animation sets the posture of every frame; give one.")
    body_given = any(v is not None for v in (percentile, stature, mass, model_file)) or \
        sex != "male"
    model = None
    if motion is not None and not body_given:
        from vitruvian.io.motion_file import read_motion as read_motion_file

        try:                      # a 'vitruvian motion' file records its body: use it
            model = read_motion_file(motion).model()
        except InputError:
            model = None          # another layout: read_motion below says what is wrong
    if model is None:
        model = build_model(sex, percentile, stature, mass, model_file)
    frames = read_motion(model, motion) if motion is not None else None   # before the skin:
    q = read_posture(model, posture) if posture is not None else None     # bad input fails fast
    skin = _skin(model)
    written = write_glb(path, model, skin, q, motion=frames)
    what = (f"animation of {len(frames[0])} frames" if frames is not None
            else "posture" if posture is not None else "bind posture")
    typer.echo(f"wrote {written} ({skin.n_vertices} vertices, {skin.n_faces} triangles, "
               f"{len(skin.segment_names)} joints, {what})")


def _export_mesh(fmt: str, path: Path, posture: Path | None, skinning: str, scale: float,
                 sex, percentile, stature, mass, model_file) -> None:
    from vitruvian.io import read_posture
    from vitruvian.io.atomic import check_outputs
    from vitruvian.io.mesh_files import write_obj, write_stl
    from vitruvian.render.raster import vertex_normals

    _check_choice("--skinning", skinning, ("dqs", "lbs"))
    if not (math.isfinite(scale) and 1e-6 <= scale <= 1e6):
        raise InputError(f"--scale {scale} is outside the allowed range 1e-06–1e+06 "
                         "(1 = metres, 1000 = millimetres).")
    check_outputs({"PATH": path}, inputs=(posture, model_file))
    model = build_model(sex, percentile, stature, mass, model_file)
    skin = _skin(model)
    state = read_posture(model, posture) if posture is not None else model.neutral_state()
    vertices = skin.pose(model, state, method=skinning, relax=True)
    if fmt == "obj":
        written = write_obj(path, vertices, skin.faces,
                            normals=vertex_normals(vertices, skin.faces), scale=scale)
    else:
        written = write_stl(path, vertices, skin.faces, scale=scale)
    typer.echo(f"wrote {written} ({skin.n_vertices} vertices, {skin.n_faces} triangles)")


def export_obj(
    path: Annotated[Path, typer.Argument(help="Output .obj file.")],
    posture: PostureOption = None, skinning: SkinningOption = "dqs",
    scale: Annotated[float, typer.Option("--scale", help="Unit scale: 1 = m, 1000 = mm.")] = 1.0,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Write the posed skin as Wavefront OBJ (with normals), for CAD.

    Example: vitruvian export obj out/cockpit.obj --posture examples/postures/cockpit.json
    """
    _export_mesh("obj", path, posture, skinning, scale, sex, percentile, stature, mass,
                 model_file)


def export_stl(
    path: Annotated[Path, typer.Argument(help="Output .stl file.")],
    posture: PostureOption = None, skinning: SkinningOption = "dqs",
    scale: Annotated[float, typer.Option("--scale", help="Unit scale: 1 = m, 1000 = mm.")] = 1.0,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Write the posed skin as binary STL, for CAD.

    Example: vitruvian export stl out/cockpit.stl --posture examples/postures/cockpit.json
    --scale 1000
    """
    _export_mesh("stl", path, posture, skinning, scale, sex, percentile, stature, mass,
                 model_file)


def register(app: typer.Typer) -> None:
    app.command("render")(render_command)
    export_app.command("gltf")(export_gltf)
    export_app.command("obj")(export_obj)
    export_app.command("stl")(export_stl)

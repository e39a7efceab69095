"""Run inside Blender's Python (the ``bpy`` module): import a BVH or glTF file into a fresh
scene and dump what Blender made of it as JSON; optionally render one frame to PNG.

    python blender_probe.py bvh motion.bvh out.json --frames 1,22,43 [--render a.png --at 43]
    python blender_probe.py gltf motion.glb out.json --times 0,0.5,1 [--render a.png --at 1]
    (--marker x,y,z adds a red sphere to the picture, in Blender coordinates)

The JSON holds the scene's frame rate and range, the armature's action range, every bone's
rest matrix (armature space) and, at each requested frame (BVH) or time [s] (glTF: frame =
time × fps), every pose bone's world head, tail and 4×4 matrix [Blender units, z up].

BVH files are imported with Scale 0.01 (cm → m) and the default axes written out
(Forward -Z, Up Y), Update Scene FPS and Update Scene Duration on; glTF files with the
importer's defaults. ``bpy`` is imported only when run (pytest collects this module for
doctests with a Python that may not have Blender).
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def _matrix(m) -> list[list[float]]:
    return [[float(v) for v in row] for row in m]


def _vector(v) -> list[float]:
    return [float(c) for c in v]


def _armature(bpy):
    arms = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    if len(arms) != 1:
        raise SystemExit(f"expected one armature, found {len(arms)}")
    return arms[0]


def _sample(bpy, arm, frame: float) -> dict:
    scene = bpy.context.scene
    whole = math.floor(frame + 1e-9)
    scene.frame_set(whole, subframe=max(0.0, frame - whole))
    world = arm.matrix_world
    bones = {}
    for pb in arm.pose.bones:
        bones[pb.name] = {"head": _vector(world @ pb.head), "tail": _vector(world @ pb.tail),
                          "matrix": _matrix(world @ pb.matrix)}
    return {"frame": frame, "bones": bones}


def _stick_figure(bpy, arm, radius: float = 0.018) -> None:
    """Cylinders along the evaluated bones and spheres at the joints (armatures do not
    render), in the current frame."""
    from mathutils import Vector

    material = bpy.data.materials.new("bone")
    material.diffuse_color = (0.85, 0.55, 0.35, 1.0)
    joint_material = bpy.data.materials.new("joint")
    joint_material.diffuse_color = (0.2, 0.35, 0.7, 1.0)
    world = arm.matrix_world
    for pb in arm.pose.bones:
        head, tail = world @ pb.head, world @ pb.tail
        axis = tail - head
        length = axis.length
        small = radius * (0.45 if "_proximal" in pb.name or "_middle" in pb.name or
                          "_distal" in pb.name or "_metacarpal" in pb.name or
                          "thumb" in pb.name else 1.0)
        if length > 1e-4 and pb.name != "pelvis":
            bpy.ops.mesh.primitive_cylinder_add(vertices=12, radius=small, depth=length,
                                                location=(head + tail) / 2)
            cyl = bpy.context.object
            cyl.rotation_mode = "QUATERNION"
            cyl.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(axis)
            cyl.data.materials.append(material)
        bpy.ops.mesh.primitive_uv_sphere_add(segments=12, ring_count=8, radius=small * 1.4,
                                             location=head)
        bpy.context.object.data.materials.append(joint_material)


def _render(bpy, arm, path: str, frame: float, *, stick: bool, marker: str = "") -> None:
    from mathutils import Vector

    scene = bpy.context.scene
    whole = math.floor(frame + 1e-9)
    scene.frame_set(whole, subframe=max(0.0, frame - whole))
    if stick:
        _stick_figure(bpy, arm)
    if marker:                                 # e.g. the reach target, Blender coordinates
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.025,
                                             location=[float(v) for v in marker.split(",")])
        target_material = bpy.data.materials.new("target")
        target_material.diffuse_color = (0.85, 0.1, 0.1, 1.0)
        bpy.context.object.data.materials.append(target_material)
    bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0.0, 0.0, 0.0))
    floor = bpy.context.object
    floor_material = bpy.data.materials.new("floor")
    floor_material.diffuse_color = (0.93, 0.93, 0.9, 1.0)
    floor.data.materials.append(floor_material)
    bpy.ops.object.light_add(type="SUN", location=(2.0, -3.0, 5.0))
    sun = bpy.context.object
    sun.data.energy = 4.0
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    target = Vector((0.0, -0.12, 0.92))
    bpy.ops.object.camera_add(location=(2.3, -2.9, 1.55))
    camera = bpy.context.object
    camera.rotation_euler = (target - camera.location).to_track_quat("-Z", "Y").to_euler()
    camera.data.lens = 50
    scene.camera = camera
    if scene.world is None:
        scene.world = bpy.data.worlds.new("world")
    scene.world.color = (0.9, 0.92, 0.95)
    scene.render.resolution_x, scene.render.resolution_y = 640, 800
    scene.render.resolution_percentage = 100
    scene.render.filepath = path
    scene.render.image_settings.file_format = "PNG"
    try:                       # the workbench needs a GPU context; Cycles runs on the CPU
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.display.shading.light = "STUDIO"
        scene.display.shading.color_type = "MATERIAL" if stick else "TEXTURE"
        bpy.ops.render.render(write_still=True)
    except RuntimeError as err:
        print(f"workbench failed ({err}); rendering with Cycles", file=sys.stderr)
        scene.render.engine = "CYCLES"
        scene.cycles.device = "CPU"
        scene.cycles.samples = 24
        for material in bpy.data.materials:
            material.use_nodes = True
            bsdf = material.node_tree.nodes.get("Principled BSDF")
            if bsdf is not None and material.name in ("bone", "joint", "floor"):
                bsdf.inputs["Base Color"].default_value = material.diffuse_color
        bpy.ops.render.render(write_still=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("kind", choices=("bvh", "gltf"))
    parser.add_argument("file")
    parser.add_argument("out")
    parser.add_argument("--frames", default="", help="BVH: Blender frames, comma separated")
    parser.add_argument("--times", default="", help="glTF: times [s], comma separated")
    parser.add_argument("--render", default="", help="PNG to render")
    parser.add_argument("--at", type=float, default=None,
                        help="frame (BVH) or time [s] (glTF) to render")
    parser.add_argument("--marker", default="", help="x,y,z of a red sphere in the picture")
    args = parser.parse_args(argv)

    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if args.kind == "bvh":
        result = bpy.ops.import_anim.bvh(filepath=args.file, global_scale=0.01,
                                         axis_forward="-Z", axis_up="Y", rotate_mode="NATIVE",
                                         update_scene_fps=True, update_scene_duration=True)
        frames = [float(f) for f in args.frames.split(",") if f.strip()]
    else:
        result = bpy.ops.import_scene.gltf(filepath=args.file)
        fps = scene.render.fps / scene.render.fps_base
        frames = [float(t) * fps for t in args.times.split(",") if t.strip()]
    if "FINISHED" not in result:
        raise SystemExit(f"Blender could not import {args.file}: {result}")
    arm = _armature(bpy)
    action = arm.animation_data.action if arm.animation_data else None
    data = {
        "blender": bpy.app.version_string,
        "fps": scene.render.fps, "fps_base": scene.render.fps_base,
        "frame_start": scene.frame_start, "frame_end": scene.frame_end,
        "action_range": _vector(action.frame_range) if action is not None else None,
        "armature": arm.name,
        "meshes": [o.name for o in scene.objects if o.type == "MESH"],
        "rest": {b.name: _matrix(b.matrix_local) for b in arm.data.bones},
        "parents": {b.name: (b.parent.name if b.parent else None) for b in arm.data.bones},
        "frames": [_sample(bpy, arm, f) for f in frames],
    }
    with open(args.out, "w", encoding="utf-8") as handle:
        json.dump(data, handle)
    if args.render:
        at = args.at
        if at is None:
            at = frames[-1] if frames else float(scene.frame_start)
        elif args.kind == "gltf":
            at *= scene.render.fps / scene.render.fps_base
        _render(bpy, arm, args.render, at, stick=args.kind == "bvh", marker=args.marker)
    return 0


if __name__ == "__main__":
    sys.exit(main())

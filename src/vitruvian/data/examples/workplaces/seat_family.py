"""Seat the 5th-percentile female, 50th and 95th-percentile male drivers in the example car.

Each manikin is seated (seat track chosen for the accelerator heel point, H-point on the
cushion, back on the backrest, both palms on the wheel at ten to two) with the interior mesh as
an obstacle; then the script reports the seat track position, the eye point, sight lines to
the instrument cluster, the road ahead and the console knob (obscured by the wheel and the
dashboard), whether the right hand reaches the console knob, and writes a side-view picture
of the three drivers overlaid.

Run: ``python examples/workplaces/seat_family.py [--png out/car_family.png]`` (after
``make_workplaces.py``; the meshes are committed).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FAMILY = (("female", 5), ("male", 50), ("male", 95))
COLOURS = ((0.85, 0.45, 0.40), (0.45, 0.62, 0.85), (0.50, 0.72, 0.45))
#: Sight-line target [m]: a road point 15 m ahead at ground level (the cabin floor is 0.30 m
#: above the road); the instrument cluster and the console knob come from the layout.
ROAD = (15.0, 0.37, -0.30)


def seat_family(layout=None):
    """``[(model, SeatingResult)]`` for the family in the car."""
    import vitruvian as vt
    from vitruvian.environment.seating import seat_manikin
    from vitruvian.environment.vehicle import VehicleLayout
    from vitruvian.tasks.mesh import MeshObstacle

    layout = layout or VehicleLayout()
    interior = MeshObstacle.from_file(HERE / "car_interior.glb")
    out = []
    for sex, percentile in FAMILY:
        model = vt.Model.from_anthropometry(sex=sex, percentile=percentile)
        out.append((model, seat_manikin(model, layout.seat(), hands=layout.wheel.grip_points(),
                                        obstacles=[interior])))
    return out


def picture(family, layout, path: Path, view: str = "side") -> Path:
    """The drivers overlaid in the car, skinned, from the side (the roof, the door and the
    centre console, which stand between the camera and the drivers, are cut away)."""
    import trimesh

    from vitruvian.io.mesh_files import read_mesh
    from vitruvian.render.raster import SceneMesh, render_meshes, vertex_normals
    from vitruvian.skin.skin import build_skin

    meshes = []
    for (model, result), colour in zip(family, COLOURS, strict=True):
        skin = build_skin(model, cache=True)
        v = skin.pose(model, np.asarray(result.posture.state.q))
        meshes.append(SceneMesh(v, skin.faces, vertex_normals(v, skin.faces), None, colour,
                                0.25, wire=False))
    seat = family[1][1].placement.seat.to_trimesh()           # the 50th male's seat position
    parts = [(read_mesh(HERE / "car_interior.glb"), (0.62, 0.64, 0.68), 1.0),
             (read_mesh(HERE / "car_wheel.glb"), (0.20, 0.20, 0.22), 1.0),
             ((np.asarray(seat.vertices), np.asarray(seat.faces)), (0.35, 0.36, 0.42), 1.0)]
    for (v, f), colour, opacity in parts:
        # the roof, door and pillars hide the drivers from the side: cut them away
        mesh = trimesh.Trimesh(v, f, process=False)
        centres = mesh.triangles_center
        cx, cy, cz = layout.console_control
        console = ((centres[:, 0] > cx - 0.46) & (centres[:, 0] < cx + 0.26)
                   & (centres[:, 1] > cy - 0.17) & (centres[:, 1] < cy + 0.05)
                   & (centres[:, 2] > 0.0) & (centres[:, 2] < cz + 0.02))
        keep = ~((centres[:, 2] > 1.1) | (centres[:, 1] > 0.62) | console)
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
        meshes.append(SceneMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                vertex_normals(np.asarray(mesh.vertices),
                                               np.asarray(mesh.faces)), None, colour, 0.15,
                                wire=False, opacity=opacity))
    lo = np.array([-0.45, 0.0, -0.05])
    hi = np.array([1.15, 0.75, 1.30])
    pic = render_meshes(meshes, view=view, style="solid", width=1280, height=900, floor=False,
                        frame_box=(lo, hi))
    return pic.save(path)


def main(argv: list[str] | None = None) -> None:
    from vitruvian.environment.sightlines import sight_lines
    from vitruvian.environment.vehicle import VehicleLayout, reachable
    from vitruvian.io.mesh_files import read_mesh

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--png", type=Path, default=None, help="write the side-view picture")
    args = parser.parse_args(argv)
    layout = VehicleLayout()
    family = seat_family(layout)
    interior = read_mesh(HERE / "car_interior.glb")
    wheel = read_mesh(HERE / "car_wheel.glb")
    both = (np.vstack([interior[0], wheel[0]]),
            np.vstack([interior[1], wheel[1] + len(interior[0])]))
    targets = {"instrument_cluster": layout.instrument_cluster, "road_15m": ROAD,
               "console_knob": layout.console_control}
    print("driver         stature  track   H-point z  eye z   cluster   road 15 m  knob reach")
    for (model, result), (sex, percentile) in zip(family, FAMILY, strict=True):
        lines = sight_lines(result.eye_point, targets, both)
        reach = reachable(model, result.posture.state.q, [layout.console_control], interior)
        track = result.placement.seat.track_position[0]
        print(f"{sex:6s} P{percentile:<3d}   {model.anthropometry.stature:.3f} m "
              f"{track * 1000:+5.0f} mm  {result.h_point[2]:.3f} m  {result.eye_point[2]:.3f} m "
              f"{lines['instrument_cluster'].obscured_fraction:6.0%} obsc. "
              f"{'seen' if lines['road_15m'].visible else 'hidden':>7s}   "
              f"{'yes' if reach[0] else 'no'}")
    if args.png is not None:
        print(f"wrote {picture(family, layout, args.png)}")


if __name__ == "__main__":
    main()

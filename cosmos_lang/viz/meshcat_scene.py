"""Drawing a `SceneView` into a meshcat `Visualizer`, and posing it for a `FrameState`.

Paths (under /cosmos): `base`, `link1`..`link6`, `tool` (one node per body, its
shapes as children at their fixed placement), `obstacles/NAME` (part_k and its
shell_k), `fixtures/NAME`, `goals/k` (triads), `setpoint` and `compliance`
(triads), `force` (an arrow: `shaft` scaled to the force, `head` at its end),
`trail` (the tool point's path), `floor` (the world's floor as a grid, `minor`
and `major` lines). Only node transforms change while running, so the same
`place` calls feed the live view and an animation frame.

Meshcat's own `/Grid` (20 m square, 0.5 m cells, at z = 0 whatever the world)
is hidden: its far lines showed as a band at shoulder height in the default
view, with nothing under the arm. `/Axes` stays: it is the world frame, at the
base of the arm, on the floor of sim/world.xml.
"""

from __future__ import annotations

import numpy as np
from meshcat import geometry as g
from meshcat.animation import AnimationFrameVisualizer

from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, Sphere
from cosmos_lang.geometry.transforms import rotation_aligning_z, rotx, trans
from cosmos_lang.viz.geometry import FORCE_MIN_N, FloorView, FrameState, SceneView, VisualItem

ROOT = "cosmos"
FORCE_SCALE_M_PER_N = 0.005  # the arrow is 5 mm long per newton
FORCE_RGBA = (0.95, 0.85, 0.10, 1.0)
TRAIL_RGBA = (0.15, 0.45, 0.95, 1.0)
# the light greys of sim/world.xml's floor; the 0.1 m lines faint, the 0.5 m lines full
FLOOR_MINOR_RGBA, FLOOR_MAJOR_RGBA = (0.82, 0.84, 0.86, 0.3), (0.82, 0.84, 0.86, 0.9)
GOAL_TRIAD_M, SETPOINT_TRIAD_M, COMPLIANCE_TRIAD_M = 0.08, 0.05, 0.12
HIDDEN_SCALE = 1e-6  # "not drawn": meshcat animations move and scale nodes, nothing else
Y_TO_Z = rotx(np.pi / 2)  # three.js cylinders run along y; ours along z


def colour(rgba) -> int:
    r, gr, b = (round(255 * c) for c in rgba[:3])
    return (r << 16) | (gr << 8) | b


def material(rgba) -> g.MeshPhongMaterial:
    opacity = float(rgba[3])
    # translucent things do not hide what is behind them
    extra = {} if opacity >= 1.0 else {"depthWrite": False}
    return g.MeshPhongMaterial(color=colour(rgba), opacity=opacity, transparent=opacity < 1.0, **extra)


def shape_objects(shape) -> list[tuple[g.Geometry, np.ndarray]]:
    """meshcat geometries (and their placement in the shape's frame) that make up `shape`."""
    if isinstance(shape, Box):
        return [(g.Box([2.0 * h for h in shape.half_extents_m]), np.eye(4))]
    if isinstance(shape, Sphere):
        return [(g.Sphere(shape.radius_m), np.eye(4))]
    if isinstance(shape, Cylinder):
        return [(g.Cylinder(2.0 * shape.half_length_m, shape.radius_m), Y_TO_Z)]
    if isinstance(shape, Cone):  # radiusTop 0: the apex at +height/2, as Cone's convention
        return [(g.Cylinder(shape.height_m, radiusTop=0.0, radiusBottom=shape.radius_m), Y_TO_Z)]
    if isinstance(shape, Capsule):
        parts = [(g.Sphere(shape.radius_m), trans(0, 0, z)) for z in (-shape.half_length_m, shape.half_length_m)]
        if shape.half_length_m > 0:
            parts.append((g.Cylinder(2.0 * shape.half_length_m, shape.radius_m), Y_TO_Z))
        return parts
    raise TypeError(f"cannot draw {type(shape).__name__}")


def draw_item(vis, item: VisualItem) -> None:
    node = vis[ROOT][item.group][item.name]
    for k, (geometry, T_shape_part) in enumerate(shape_objects(item.shape)):
        node[f"g{k}"].set_object(geometry, material(item.rgba))
        node[f"g{k}"].set_transform(T_shape_part)
    node.set_transform(item.pose.matrix())


def line(points_m: np.ndarray, rgba) -> g.Line:
    return g.Line(g.PointsGeometry(np.asarray(points_m, dtype=np.float32).T), g.LineBasicMaterial(color=colour(rgba)))


def floor_lines(floor: FloorView) -> tuple[np.ndarray, np.ndarray]:
    """(2k, 3) segment end points of the floor grid's minor and major lines, at the floor's height."""
    n = int(round(floor.half_extent_m / floor.cell_m))
    minor, major = [], []
    for i in range(-n, n + 1):
        c, h = i * floor.cell_m, n * floor.cell_m
        lines = major if i % floor.major_every == 0 else minor
        lines += [(c, -h, floor.z_m), (c, h, floor.z_m), (-h, c, floor.z_m), (h, c, floor.z_m)]
    return np.array(minor, dtype=float).reshape(-1, 3), np.array(major, dtype=float).reshape(-1, 3)


def draw_floor(vis, floor: FloorView | None) -> None:
    """The world's floor as a grid under the arm, in place of Meshcat's own grid."""
    vis["/Grid"].set_property("visible", False)
    if floor is None:
        return
    for name, points, rgba in zip(("minor", "major"), floor_lines(floor), (FLOOR_MINOR_RGBA, FLOOR_MAJOR_RGBA)):
        if len(points):
            geometry = g.PointsGeometry(np.asarray(points, dtype=np.float32).T)
            lines = g.LineBasicMaterial(color=colour(rgba), opacity=float(rgba[3]), depthWrite=False)  # never hides a thing
            vis[ROOT]["floor"][name].set_object(g.LineSegments(geometry, lines))


def draw_scene(vis, view: SceneView) -> None:
    """(Re)draw everything of `view` (the moving nodes still need a `place_state`)."""
    vis[ROOT].delete()
    draw_floor(vis, view.floor)
    for item in view.items:
        draw_item(vis, item)
    for name, pose in view.fixtures:
        vis[ROOT]["fixtures"][name].set_transform(pose.matrix())
    for k, pose in enumerate(view.goals):
        vis[ROOT]["goals"][f"goal_{k}"].set_object(g.triad(GOAL_TRIAD_M))
        vis[ROOT]["goals"][f"goal_{k}"].set_transform(pose.matrix())
    vis[ROOT]["setpoint"].set_object(g.triad(SETPOINT_TRIAD_M))
    vis[ROOT]["compliance"].set_object(g.triad(COMPLIANCE_TRIAD_M))
    arrow = material(FORCE_RGBA)
    vis[ROOT]["force"]["shaft"]["g"].set_object(g.Cylinder(1.0, 0.006), arrow)  # unit length, scaled along z
    vis[ROOT]["force"]["shaft"]["g"].set_transform(trans(0, 0, 0.5) @ Y_TO_Z)
    vis[ROOT]["force"]["head"].set_object(g.Cylinder(0.03, radiusTop=0.0, radiusBottom=0.014), arrow)


def set_camera(vis) -> None:
    """Look at the arm's workspace from the front right, above the table."""
    vis["/Cameras/default"].set_transform(trans(0.35, 0.0, 0.35))  # the orbit centre
    vis["/Cameras/default/rotated/<object>"].set_property("position", [1.0, 0.55, -0.9])  # three.js: y up, z = -y_world


def place(node, T: np.ndarray, scale=(1.0, 1.0, 1.0)) -> None:
    """Pose a node: live (`Visualizer`, the scale in the matrix) or in an animation frame (a scale track)."""
    if isinstance(node, AnimationFrameVisualizer):
        node.set_transform(T)
        node.set_property("scale", "vector3", [float(s) for s in scale])
    else:
        node.set_transform(T @ np.diag([*scale, 1.0]))


def place_state(vis, state: FrameState) -> None:
    """Pose every moving node for `state`."""
    root = vis[ROOT]
    for name, T in state.bodies:
        place(root[name], T)
    for name, T in state.obstacles:
        place(root["obstacles"][name], T)
    place(root["setpoint"], state.setpoint)
    hidden = (HIDDEN_SCALE,) * 3
    place(root["compliance"], state.tool_point if state.compliance is None else state.compliance,
          hidden if state.compliance is None else (1.0, 1.0, 1.0))
    force = float(np.linalg.norm(state.force_N))
    T_arrow = np.eye(4)
    T_arrow[:3, 3] = state.tool_point[:3, 3]
    if force >= FORCE_MIN_N:
        T_arrow[:3, :3] = rotation_aligning_z(state.force_N)
    length = max(force * FORCE_SCALE_M_PER_N, HIDDEN_SCALE)
    place(root["force"], T_arrow, (1.0, 1.0, 1.0) if force >= FORCE_MIN_N else hidden)
    place(root["force"]["shaft"], np.eye(4), (1.0, 1.0, length))
    place(root["force"]["head"], trans(0, 0, length) @ Y_TO_Z)


def draw_trail(vis, points_m) -> None:
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if len(points) >= 2:
        vis[ROOT]["trail"].set_object(line(points, TRAIL_RGBA))

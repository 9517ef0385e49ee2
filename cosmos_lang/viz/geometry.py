"""The scene of a plan as visual items (what to draw, where, in which colour) and its state at a tick.

No meshcat here: plain values, drawn by `cosmos_lang.viz.meshcat_scene`.

Everything comes from the plan (a recording's `meta["plan"]` read back with
`Plan.from_dict`), so a replay needs nothing but the recording. The arm and tool
shapes are the plant's (`ArmParams`, `sized_tool`, placed with
`cosmos_lang.robot.kinematic_tree` as `cosmos_lang.plant.arm_spec` does), in
the plant's colours. Each obstacle part gets a fainter *shell*: the part
inflated by the obstacle's influence distance rho0 (exact for spheres and
capsules; for boxes, cylinders and cones the primitive of the same kind with
every face moved out by rho0, which contains the true, rounded, set).

Body poses for a q: body i (`link1`..`link6`) sits at joint frame {i-1} of its
parent turned by q_i about z, the tool body at the flange of the last; these
are the placements `cosmos_lang.plant.arm_spec` gives MuJoCo (the same
`cosmos_lang.robot.kinematic_tree` functions), so a shape drawn at
T_world_body @ T_body_shape is where the plant has it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import (
    Box,
    Capsule,
    Cone,
    Cylinder,
    PlacedShape,
    Shape,
    Sphere,
)
from cosmos_lang.geometry.transforms import matrix_from_quat
from cosmos_lang.lang.plan import JointTarget, Plan, PoseTarget, Segment
from cosmos_lang.plant.geoms import ARM_RGBA, BASE_RGBA, TOOL_RGBA
from cosmos_lang.plant.scene import FIXTURE_RGBA, OBSTACLE_RGBA
from cosmos_lang.robot.kinematic_tree import (
    T_last_body_flange,
    distal_in_body,
    joint_placements,
)
from cosmos_lang.resources import sim_file
from cosmos_lang.robot.params import ArmParams, Tool
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.setpoints.obstacles import Obstacle, Waypoints

TOOL_BODY = "tool"


def _rot_z(angle_rad: float) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def body_names(params: ArmParams) -> tuple[str, ...]:
    """The moving bodies in chain order: the links, then the tool."""
    return tuple(link.name for link in params.links) + (TOOL_BODY,)


def body_poses(params: ArmParams, q_rad) -> dict[str, np.ndarray]:
    """(4, 4) T_world_body of every moving body (links and tool) at joint angles `q_rad` (n,)."""
    q = np.asarray(q_rad, dtype=float)
    if q.shape != (params.dof,):
        raise ValueError(f"q has shape {q.shape}, the arm has {params.dof} joints")
    poses: dict[str, np.ndarray] = {}
    T_world_parent = np.eye(4)  # link 1 hangs from the world body at identity (arm_spec)
    for link, T_parent_joint, q_i in zip(params.links, joint_placements(params), q):
        T_world_parent = T_world_parent @ T_parent_joint @ _rot_z(q_i)
        poses[link.name] = T_world_parent
    poses[TOOL_BODY] = T_world_parent @ T_last_body_flange(params)
    return poses


SHELL_ALPHA = 0.12  # the rho0 shell: the obstacle's colour, much fainter


@dataclass(frozen=True)
class VisualItem:
    """A primitive at `pose` in its group's frame (`group`: "base", a body name, "obstacles/NAME", ...)."""

    group: str
    name: str
    shape: Shape
    pose: Pose
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class ObstacleView:
    name: str
    pose: Pose  # at t = 0
    moving: bool


@dataclass(frozen=True)
class ComplianceView:
    """The compliance frame of one motion instruction: `frame` in the tool frame if `attached_to_tool`, else world."""

    frame: Pose
    attached_to_tool: bool


@dataclass(frozen=True)
class FloorView:
    """The world's floor (sim/world.xml), drawn as a grid under the arm: square, centred on the base."""

    z_m: float  # the floor plane's height in the world
    half_extent_m: float  # the grid covers |x|, |y| <= this: the arm's reach, within the floor's own size
    cell_m: float = 0.1
    major_every: int = 5  # a darker line every 5 cells (0.5 m)


@dataclass(frozen=True)
class SceneView:
    params: ArmParams
    tool: Tool
    start_q_rad: tuple[float, ...]
    items: tuple[VisualItem, ...]
    obstacles: tuple[ObstacleView, ...]
    fixtures: tuple[tuple[str, Pose], ...]
    goals: tuple[Pose, ...]  # the tool-point targets known before the run (absolute poses, joint targets)
    compliance: tuple[tuple[int, ComplianceView], ...]  # (instruction index, its frame)
    floor: FloorView | None = None  # None: the world has no horizontal plane

    def compliance_of(self, instruction: int) -> ComplianceView | None:
        return dict(self.compliance).get(int(instruction))


def shell(placed: PlacedShape, rho0_m: float) -> PlacedShape:
    """A primitive containing every point within `rho0_m` of `placed` (equal to that set for spheres, capsules).

    Boxes, cylinders and cones: each face moved out by rho0 (the intersection of the
    moved half-spaces contains the true set, whose edges are rounded).
    """
    shape, pose = placed.shape, placed.pose
    if isinstance(shape, Sphere):
        return PlacedShape(Sphere(shape.radius_m + rho0_m), pose)
    if isinstance(shape, Capsule):
        return PlacedShape(Capsule(shape.radius_m + rho0_m, shape.half_length_m), pose)
    if isinstance(shape, Box):
        return PlacedShape(Box(tuple(h + rho0_m for h in shape.half_extents_m)), pose)
    if isinstance(shape, Cylinder):
        return PlacedShape(Cylinder(shape.radius_m + rho0_m, shape.half_length_m + rho0_m), pose)
    if isinstance(shape, Cone):
        # the same half-angle: the sides move out by rho0 (apex up by rho0 / sin), the base down by rho0
        apex_rise = rho0_m * np.hypot(shape.radius_m, shape.height_m) / shape.radius_m
        height = shape.height_m + rho0_m + apex_rise
        T_part_shell = np.eye(4)
        T_part_shell[2, 3] = 0.5 * (apex_rise - rho0_m)  # the new centre, on the axis
        return PlacedShape(Cone(height * shape.radius_m / shape.height_m, height),
                           Pose.from_matrix(pose.matrix() @ T_part_shell))
    raise TypeError(f"no shell for {type(shape).__name__}")


def _start_pose(obstacle: Obstacle) -> Pose:
    """Where the obstacle is at t = 0 (a path starts at its first pose, whatever the declared one)."""
    if isinstance(obstacle.motion, Waypoints):
        return obstacle.motion.poses[0]
    return obstacle.pose


def arm_items(params: ArmParams, tool: Tool) -> list[VisualItem]:
    """The base, link and tool shapes, each in its body's frame, as the plant places them."""
    items = [VisualItem("base", f"base_{k}", p.shape, p.pose, BASE_RGBA) for k, p in enumerate(params.base_shapes)]
    for link in params.links:
        for k, placed in enumerate(link.shapes):
            T_body_shape = distal_in_body(link, placed.pose)
            items.append(VisualItem(link.name, f"{link.name}_{k}", placed.shape, Pose.from_matrix(T_body_shape), ARM_RGBA))
    items += [VisualItem(TOOL_BODY, f"tool_{k}", p.shape, p.pose, TOOL_RGBA) for k, p in enumerate(tool.parts)]
    return items


GRID_STEP_M = 0.5  # the grid's extent is a whole number of these (its major lines)


def reach_m(params: ArmParams, tool: Tool) -> float:
    """An upper bound of the tool point's distance from the joint-1 axis: the links after the first, the flange, the tool."""
    links = sum(float(np.hypot(link.a_m, link.d_m)) for link in params.links[1:])
    return links + float(np.linalg.norm(params.T_6_flange.position_m)) + float(np.linalg.norm(tool.T_flange_tool_point.position_m))


def floor_view(params: ArmParams, tool: Tool, world_file: str | Path | None = None) -> FloorView | None:
    """The floor of the world the plant is built in: its highest horizontal plane under the arm's base, if any.

    Its height is the plane's, as MuJoCo places it; the grid covers the arm's reach (a margin,
    rounded up to GRID_STEP_M) where the plane is that large.
    """
    import mujoco

    path = Path(world_file) if world_file is not None else sim_file("world.xml")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except Exception:  # a broken world file is the plant's error to report; the view goes without a floor
        return None
    planes = []
    for k in range(model.ngeom):
        if model.geom_type[k] != mujoco.mjtGeom.mjGEOM_PLANE or model.geom_bodyid[k] != 0:
            continue
        normal = matrix_from_quat(model.geom_quat[k])[:, 2]
        if abs(normal[2]) > 1.0 - 1e-9 and model.geom_pos[k][2] <= 1e-9:
            size = model.geom_size[k][:2]  # half sizes; 0 means infinite
            half = min((float(v) for v in size if v > 0), default=np.inf)
            planes.append((float(model.geom_pos[k][2]), half))
    if not planes:
        return None
    z, plane_half = max(planes)
    wanted = GRID_STEP_M * np.ceil((reach_m(params, tool) + 0.1) / GRID_STEP_M)
    return FloorView(z, float(min(wanted, plane_half)))


def scene_view(plan: Plan, params: ArmParams | None = None) -> SceneView:
    """The scene of `plan` (for a recording's, `Plan.from_dict(recording.meta["plan"])`)."""
    params = params if params is not None else plan.robot.models()[1]  # the simulated arm, as it was drawn
    tool = sized_tool(params, plan.tool.name, **dict(plan.tool.options))
    items = arm_items(params, tool)
    obstacles = []
    for obstacle in plan.obstacles:
        group = f"obstacles/{obstacle.name}"
        for k, placed in enumerate(obstacle.parts):
            items.append(VisualItem(group, f"part_{k}", placed.shape, placed.pose, OBSTACLE_RGBA))
            inflated = shell(placed, obstacle.rho0_m)
            shell_rgba = (*OBSTACLE_RGBA[:3], SHELL_ALPHA)
            items.append(VisualItem(group, f"shell_{k}", inflated.shape, inflated.pose, shell_rgba))
        obstacles.append(ObstacleView(obstacle.name, _start_pose(obstacle), obstacle.moving))
    fixtures = []
    for fixture in plan.fixtures:
        group = f"fixtures/{fixture.name}"
        items += [VisualItem(group, f"part_{k}", p.shape, p.pose, FIXTURE_RGBA) for k, p in enumerate(fixture.parts)]
        fixtures.append((fixture.name, fixture.pose))
    goals, compliance = [], []
    for index, instruction in enumerate(plan.instructions):
        if not isinstance(instruction, Segment):
            continue
        match instruction.target:
            case PoseTarget(pose=pose):
                goals.append(pose)
            case JointTarget(q_rad=q_rad):
                T_world_flange = body_poses(params, q_rad)[TOOL_BODY]
                goals.append(Pose.from_matrix(T_world_flange @ tool.T_flange_tool_point.matrix()))
        if instruction.compliance is not None:
            c = instruction.compliance
            compliance.append((index, ComplianceView(c.frame, c.attached_to_tool)))
    return SceneView(params, tool, tuple(plan.start_q_rad), tuple(items), tuple(obstacles), tuple(fixtures),
                     tuple(goals), tuple(compliance), floor_view(params, tool))


# ---------------------------------------------------------------- the moving part, tick by tick
FORCE_MIN_N = 0.5  # a sensed force below this is not drawn (sensor noise, free motion)


@dataclass(frozen=True)
class FrameState:
    """Poses (4, 4) in the world of what moves; `compliance` None outside compliant motions."""

    bodies: tuple[tuple[str, np.ndarray], ...]
    obstacles: tuple[tuple[str, np.ndarray], ...]
    tool_point: np.ndarray
    setpoint: np.ndarray
    compliance: np.ndarray | None
    force_N: np.ndarray  # (3,) sensed force, robot on environment, world axes


def _pose(position_m, rotation) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = position_m
    return T


def initial_state(view: SceneView) -> FrameState:
    """The scene before the run: the arm at the plan's start, obstacles at their poses of t = 0."""
    bodies = body_poses(view.params, view.start_q_rad)
    T_world_tool = bodies["tool"] @ view.tool.T_flange_tool_point.matrix()
    return FrameState(tuple(bodies.items()), tuple((o.name, o.pose.matrix()) for o in view.obstacles),
                      T_world_tool, T_world_tool, None, np.zeros(3))


def state_from_row(view: SceneView, row: dict) -> FrameState:
    """The state of one tick: `row` maps channel names to that tick's values (see docs/recording.md)."""
    bodies = body_poses(view.params, row["q_rad"])
    T_world_tool = _pose(row["position_m"], row["rotation"])
    obstacles = []
    positions, quats = row.get("obstacle_position_m"), row.get("obstacle_quat_wxyz")
    for k, obstacle in enumerate(view.obstacles):
        if positions is not None and k < len(positions):
            obstacles.append((obstacle.name, _pose(positions[k], matrix_from_quat(quats[k]))))
        else:
            obstacles.append((obstacle.name, obstacle.pose.matrix()))
    compliance = None
    frame = view.compliance_of(int(row.get("instruction", -1)))
    if frame is not None:
        compliance = T_world_tool @ frame.frame.matrix() if frame.attached_to_tool else frame.frame.matrix()
    return FrameState(tuple(bodies.items()), tuple(obstacles), T_world_tool,
                      _pose(row["desired_position_m"], row["desired_rotation"]), compliance,
                      np.asarray(row["wrench_world"][:3], dtype=float))


def recording_row(channels: dict, tick: int) -> dict:
    """Row `tick` of a recording's channels, as `recorder.latest()` gives it."""
    return {name: values[tick] for name, values in channels.items()}

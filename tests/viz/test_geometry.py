"""The drawn scene is the plant's (shapes, sizes, places, colours, body poses for q); shells; a tick's state."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cosmos_lang import compile_source
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import (
    Box,
    Capsule,
    Cone,
    Cylinder,
    PlacedShape,
    Sphere,
)
from cosmos_lang.geometry.transforms import matrix_from_quat, rotx
from cosmos_lang.plant.scene import FIXTURE_RGBA, Scene, SceneObject, compile_scene
from cosmos_lang.robot.choice import built_in
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.runtime.obstacle_scene import scene_objects
from cosmos_lang.viz.geometry import (
    SHELL_ALPHA,
    TOOL_BODY,
    body_names,
    body_poses,
    initial_state,
    recording_row,
    scene_view,
    shell,
    state_from_row,
)


def mujoco_size(shape) -> tuple[int, list[float]]:
    if isinstance(shape, Box):
        return mujoco.mjtGeom.mjGEOM_BOX, list(shape.half_extents_m)
    if isinstance(shape, Cylinder):
        return mujoco.mjtGeom.mjGEOM_CYLINDER, [shape.radius_m, shape.half_length_m]
    if isinstance(shape, Sphere) or (isinstance(shape, Capsule) and shape.half_length_m == 0):
        return mujoco.mjtGeom.mjGEOM_SPHERE, [shape.radius_m]
    if isinstance(shape, Capsule):
        return mujoco.mjtGeom.mjGEOM_CAPSULE, [shape.radius_m, shape.half_length_m]
    return mujoco.mjtGeom.mjGEOM_MESH, []


@pytest.fixture(scope="module")
def plant_and_view(scene_plan):
    """The plant's model of the plan, built as runtime.build does, with the test's own MjData."""
    params = load_arm_params()
    tool = sized_tool(params, scene_plan.tool.name, **dict(scene_plan.tool.options))
    fixtures = tuple(SceneObject(f.name, f.parts, f.pose, rgba=FIXTURE_RGBA) for f in scene_plan.fixtures)
    model = compile_scene(Scene(params=params, tool=tool, objects=scene_objects(scene_plan.obstacles) + fixtures))
    data = mujoco.MjData(model)
    data.qpos[:] = scene_plan.start_q_rad
    mujoco.mj_kinematics(model, data)
    return model, data, scene_view(scene_plan, params)


def group_pose(view, group: str) -> np.ndarray:
    if group == "base":
        return np.eye(4)
    kind, _, name = group.partition("/")
    if kind == "obstacles":
        return next(o.pose for o in view.obstacles if o.name == name).matrix()
    if kind == "fixtures":
        return dict(view.fixtures)[name].matrix()
    return body_poses(view.params, view.start_q_rad)[group]


def plant_geom_name(item) -> str:
    kind, _, name = item.group.partition("/")
    return f"obj_{name}_{item.name.split('_')[1]}" if kind in ("obstacles", "fixtures") else item.name


def test_every_plant_geom_is_drawn_with_its_size_place_and_colour(plant_and_view):
    model, data, view = plant_and_view
    solid = [item for item in view.items if not item.name.startswith("shell_")]
    drawn = {plant_geom_name(item): item for item in solid}
    plant_geoms = {model.geom(i).name for i in range(model.ngeom) if model.geom_bodyid[i] != 0 or
                   model.geom(i).name.startswith("base_")}
    assert plant_geoms == set(drawn), "every arm, tool, obstacle and fixture geom, and nothing else"
    for name, item in drawn.items():
        geom = model.geom(name)
        kind, size = mujoco_size(item.shape)
        assert geom.type[0] == kind, name
        np.testing.assert_allclose(geom.size[: len(size)], size, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(geom.rgba, item.rgba, atol=1e-6, err_msg=name)
        if kind == mujoco.mjtGeom.mjGEOM_MESH:  # MuJoCo re-centres meshes: compare the cone's extent instead
            vertices = model.mesh_vert[model.mesh_vertadr[geom.dataid[0]]:][: model.mesh_vertnum[geom.dataid[0]]]
            extent = vertices.max(axis=0) - vertices.min(axis=0)
            np.testing.assert_allclose(sorted(extent), sorted([2 * item.shape.radius_m] * 2 + [item.shape.height_m]),
                                       atol=1e-3, err_msg=name)
            continue
        T_world_item = group_pose(view, item.group) @ item.pose.matrix()
        np.testing.assert_allclose(T_world_item[:3, 3], data.geom_xpos[geom.id], atol=1e-9, err_msg=name)
        np.testing.assert_allclose(T_world_item[:3, :3], data.geom_xmat[geom.id].reshape(3, 3), atol=1e-9, err_msg=name)


def test_each_obstacle_part_has_a_fainter_shell_from_its_rho0(scene_plan, plant_and_view):
    _, _, view = plant_and_view
    rho0 = {o.name: o.rho0_m for o in scene_plan.obstacles}
    assert rho0["post"] == pytest.approx(0.07)
    parts = {(i.group, i.name[len("part_"):]): i for i in view.items if i.name.startswith("part_")}
    shells = [i for i in view.items if i.name.startswith("shell_")]
    assert len(shells) == sum(len(o.parts) for o in scene_plan.obstacles) == 6
    for item in shells:
        part = parts[(item.group, item.name[len("shell_"):])]
        expected = shell(PlacedShape(part.shape, part.pose), rho0[item.group.split("/")[1]])
        assert (item.shape, item.pose) == (expected.shape, expected.pose)
        assert item.rgba[:3] == part.rgba[:3] and item.rgba[3] == SHELL_ALPHA < part.rgba[3]


def inside(shape, p: np.ndarray) -> np.ndarray:
    """Whether points p (n, 3), in the shape's frame, are in the shape (boundary included, 1e-9)."""
    x, y, z = p.T
    eps = 1e-9
    if isinstance(shape, Sphere):
        return np.linalg.norm(p, axis=1) <= shape.radius_m + eps
    if isinstance(shape, Capsule):
        axis = np.column_stack([0 * x, 0 * y, np.clip(z, -shape.half_length_m, shape.half_length_m)])
        return np.linalg.norm(p - axis, axis=1) <= shape.radius_m + eps
    if isinstance(shape, Box):
        return np.all(np.abs(p) <= np.array(shape.half_extents_m) + eps, axis=1)
    if isinstance(shape, Cylinder):
        return (np.hypot(x, y) <= shape.radius_m + eps) & (np.abs(z) <= shape.half_length_m + eps)
    h = shape.height_m
    return (np.abs(z) <= h / 2 + eps) & (np.hypot(x, y) <= shape.radius_m * (h / 2 - z) / h + eps)


def surface_points(shape, rng, n: int = 4000) -> np.ndarray:
    """Points on the boundary of `shape`: from its centre, out along random directions until they leave it."""
    p = np.zeros((n, 3))
    direction = rng.normal(size=p.shape)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    for k in range(40):  # bisection of the distance to the boundary
        step = 0.8 / 2**k
        moved = p + step * direction
        p = np.where(inside(shape, moved)[:, None], moved, p)
    return p


@pytest.mark.parametrize("shape", [Sphere(0.1), Capsule(0.05, 0.1), Box((0.05, 0.1, 0.15)), Cylinder(0.1, 0.2),
                                   Cone(0.1, 0.2), Cone(0.2, 0.05)], ids=repr)
def test_a_shell_contains_every_point_within_rho0_of_its_shape(shape):
    rho0 = 0.05
    rng = np.random.default_rng(3)
    placed = PlacedShape(shape, Pose((0.1, 0.2, 0.3), (0.9, 0.1, 0.3, 0.2)))
    inflated = shell(placed, rho0)
    boundary = surface_points(shape, rng)
    direction = rng.normal(size=boundary.shape)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    near = boundary + rho0 * direction * rng.uniform(0, 1, size=(len(boundary), 1)) ** (1 / 3)
    near = np.vstack([near, boundary + rho0 * direction])  # and the rho0 surface itself
    T_shell_part = inflated.pose.inverse().matrix() @ placed.pose.matrix()
    in_shell = T_shell_part[:3, :3] @ near.T + T_shell_part[:3, 3:4]
    assert len(near) > 1000 and inside(inflated.shape, in_shell.T).all()
    if isinstance(shape, (Sphere, Capsule)):  # exact: the shell's own surface is rho0 away
        far = boundary + (rho0 + 1e-3) * direction
        outward = ~inside(shape, boundary + 1e-6 * direction)
        in_shell = T_shell_part[:3, :3] @ far[outward].T + T_shell_part[:3, 3:4]
        assert not inside(inflated.shape, in_shell.T).all()


def test_goals_moving_obstacles_and_a_recording_give_the_same_scene(scene_plan, plant_and_view):
    _, _, view = plant_and_view
    moving = {o.name: o.moving for o in view.obstacles}
    assert moving == {"box1": False, "post": False, "cone1": False, "ball": True, "lamp": False}
    pose_target, joint_target = view.goals  # the line's target and, through the kinematics, qn's tool point
    np.testing.assert_allclose(pose_target.position_m, (0.55, -0.15, 0.30), atol=1e-12)
    qn = view.params.configuration("qn")
    T = body_poses(view.params, qn)["tool"] @ view.tool.T_flange_tool_point.matrix()
    np.testing.assert_allclose(joint_target.matrix(), T, atol=1e-12)
    import json

    from cosmos_lang.lang.plan import Plan

    stored = Plan.from_dict(json.loads(scene_plan.to_json()))  # what a recording's meta holds, read back
    again = scene_view(stored, view.params)
    assert again.items == view.items and again.goals == view.goals and again.obstacles == view.obstacles  # bit for bit


# ---------------------------------------------------------------- body poses for q
@pytest.fixture(scope="module")
def plant_model():
    params = load_arm_params()
    return params, compile_scene(Scene(params=params, tool="peg"))


@pytest.fixture(scope="module")
def panda_model():
    params = built_in("panda").model()
    return params, compile_scene(Scene(params=params, tool="hand"))


@pytest.mark.parametrize("arm", ["plant_model", "panda_model"], ids=["puma560", "panda"])
def test_body_poses_match_mujoco_for_random_q(arm, request):
    params, model = request.getfixturevalue(arm)
    data = mujoco.MjData(model)  # the test's own data: nothing of a running plant is touched
    rng = np.random.default_rng(7)
    lo = np.array([link.q_min_rad for link in params.links])
    hi = np.array([link.q_max_rad for link in params.links])
    for _ in range(20):
        q = rng.uniform(lo, hi)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        poses = body_poses(params, q)
        assert set(poses) == set(body_names(params))
        for name, T in poses.items():
            body = model.body(name).id
            np.testing.assert_allclose(T[:3, 3], data.xpos[body], atol=1e-9, err_msg=name)
            np.testing.assert_allclose(T[:3, :3], data.xmat[body].reshape(3, 3), atol=1e-9, err_msg=name)


def test_the_tool_body_is_the_last_and_a_wrong_q_is_refused(plant_model):
    params, _ = plant_model
    assert body_names(params)[-1] == TOOL_BODY
    with pytest.raises(ValueError, match="6 joints"):
        body_poses(params, np.zeros(5))


# ---------------------------------------------------------------- the state of a tick
COMPLIANT = """\
tool peg
start at qdown
obstacle ball sphere radius 50 mm at trans(500 mm, 300 mm, 300 mm) moving velocity (0 mm/s, 50 mm/s, 0 mm/s)
comply in tool on tool with z force 5 N limit 15 mm/s {
    wait until force z in tool > 4 N or timeout 1 s
}
"""


def a_row(view, instruction: int) -> dict:
    rng = np.random.default_rng(1)
    return {
        "q_rad": np.array(view.start_q_rad) + rng.normal(scale=0.1, size=6),
        "position_m": np.array([0.5, -0.1, 0.3]), "rotation": rotx(np.pi)[:3, :3],
        "desired_position_m": np.array([0.5, -0.1, 0.29]), "desired_rotation": np.eye(3),
        "wrench_world": np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]), "instruction": np.int32(instruction),
        "obstacle_position_m": np.array([[0.5, 0.35, 0.3]]), "obstacle_quat_wxyz": np.array([[0.0, 1.0, 0.0, 0.0]]),
    }


def test_a_row_poses_the_arm_the_moving_obstacle_and_the_compliance_frame_on_the_tool():
    plan = compile_source(COMPLIANT, "c.cos")
    view = scene_view(plan)
    [(index, compliance)] = view.compliance  # the one compliant motion, in the tool frame
    assert compliance.attached_to_tool
    row = a_row(view, index)
    state = state_from_row(view, row)
    for name, T in body_poses(view.params, row["q_rad"]).items():
        np.testing.assert_allclose(dict(state.bodies)[name], T, atol=1e-12)
    [(name, T_ball)] = state.obstacles
    assert name == "ball"
    np.testing.assert_allclose(T_ball[:3, 3], [0.5, 0.35, 0.3])
    np.testing.assert_allclose(T_ball[:3, :3], matrix_from_quat([0, 1, 0, 0]), atol=1e-12)
    np.testing.assert_allclose(state.tool_point[:3, 3], row["position_m"])
    np.testing.assert_allclose(state.compliance, state.tool_point @ compliance.frame.matrix(), atol=1e-12)
    np.testing.assert_allclose(state.setpoint[:3, 3], row["desired_position_m"])
    np.testing.assert_allclose(state.force_N, [1.0, 2.0, 3.0])
    assert state_from_row(view, a_row(view, index + 1)).compliance is None  # outside the compliant motion


def test_the_state_before_the_run_is_the_plans_start(scene_plan):
    view = scene_view(scene_plan)
    state = initial_state(view)
    np.testing.assert_allclose(dict(state.bodies)["tool"], body_poses(view.params, scene_plan.start_q_rad)["tool"])
    assert [name for name, _ in state.obstacles] == [o.name for o in scene_plan.obstacles]
    assert state.compliance is None and not state.force_N.any()


def test_recording_row_takes_one_tick_of_every_channel():
    channels = {"a": np.arange(6).reshape(3, 2), "b": np.arange(3)}
    row = recording_row(channels, 1)
    assert row["a"].tolist() == [2, 3] and row["b"] == 1

"""Scenes: primitives and compositions as fixed or moving bodies, contact, broken files."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry import Box, Cone, Cylinder, PlacedShape, Pose, Sphere
from cosmos_lang.geometry.transforms import rotx
from cosmos_lang.plant import Plant, Scene, SceneObject
from cosmos_lang.robot import Puma560

# Tool pointing straight down, peg tip at (0.5963, -0.1501, 0.5012) m.
Q_TOOL_DOWN = np.radians([0, 45, -180, 0, -45, 0])


def geom(plant: Plant, name: str) -> int:
    return mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_GEOM, name)


def test_every_primitive_compiles_with_its_dimensions():
    objects = (
        SceneObject("box", (PlacedShape(Box((0.1, 0.2, 0.3))),), Pose((1, 0, 0.3))),
        SceneObject("cyl", (PlacedShape(Cylinder(0.05, 0.2)),), Pose((1, 1, 0.2))),
        SceneObject("ball", (PlacedShape(Sphere(0.07)),), Pose((-1, 1, 0.5))),
        SceneObject("cone", (PlacedShape(Cone(0.1, 0.4)),), Pose((-1, -1, 0.2))),
    )
    plant = Plant(Scene(objects=objects))
    m = plant.model
    np.testing.assert_allclose(m.geom_size[geom(plant, "obj_box_0")], [0.1, 0.2, 0.3])
    np.testing.assert_allclose(m.geom_size[geom(plant, "obj_cyl_0")][:2], [0.05, 0.2])
    np.testing.assert_allclose(m.geom_size[geom(plant, "obj_ball_0")][0], 0.07)
    assert m.geom_type[geom(plant, "obj_cone_0")] == mujoco.mjtGeom.mjGEOM_MESH


def mesh_world_vertices(plant: Plant, name: str) -> np.ndarray:
    m, d = plant.model, plant._data
    g = geom(plant, name)
    mesh = m.geom_dataid[g]
    start, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
    local = m.mesh_vert[start : start + count].astype(float)
    return d.geom_xpos[g] + local @ d.geom_xmat[g].reshape(3, 3).T


def test_cone_mesh_stands_where_its_pose_puts_it():
    # MuJoCo re-centres meshes at their centroid; the cone must still be where we said.
    T = np.eye(4)
    T[:3, :3] = rotx(np.pi / 2)[:3, :3]
    T[:3, 3] = (0.5, 0.8, 0.4)
    cone = Cone(0.1, 0.3)
    plant = Plant(Scene(objects=(SceneObject("c", (PlacedShape(cone),), Pose.from_matrix(T)),)))
    world = mesh_world_vertices(plant, "obj_c_0")
    expected = (T @ np.column_stack([cone.mesh_vertices(), np.ones(33)]).T).T[:, :3]
    for v in expected:  # same point set (MuJoCo may reorder vertices)
        assert np.min(np.linalg.norm(world - v, axis=1)) < 1e-6


def test_a_composed_object_places_each_part_in_the_object_frame():
    parts = (
        PlacedShape(Box((0.2, 0.2, 0.02))),
        PlacedShape(Cylinder(0.02, 0.1), Pose((0.1, 0.0, 0.12))),
    )
    plant = Plant(Scene(objects=(SceneObject("table", parts, Pose((0.5, 0.5, 0.3))),)))
    np.testing.assert_allclose(plant._data.geom_xpos[geom(plant, "obj_table_1")], [0.6, 0.5, 0.42], atol=1e-12)


def test_moving_objects_move_and_fixed_ones_refuse_to():
    ball = (PlacedShape(Sphere(0.05)),)
    scene = Scene(objects=(SceneObject("m", ball, Pose((1, 0, 1)), moving=True), SceneObject("f", ball, Pose((1, 1, 1)))))
    plant = Plant(scene)
    plant.set_object_pose("m", Pose((0.2, 0.3, 0.4)))
    np.testing.assert_allclose(plant._data.geom_xpos[geom(plant, "obj_m_0")], [0.2, 0.3, 0.4])
    plant.step(np.zeros(6), n_steps=10)  # physics does not move a mocap body
    np.testing.assert_allclose(plant._data.geom_xpos[geom(plant, "obj_m_0")], [0.2, 0.3, 0.4])
    with pytest.raises(Exception, match="fixed"):
        plant.set_object_pose("f", Pose())


def test_pressing_the_peg_on_a_table_gives_the_commanded_contact_force():
    """Gamma = g(q) + J^T F: at rest on a table the contact and the wrist sensor see F (physics)."""
    arm = Puma560("peg")
    tip = arm.tool_pose(Q_TOOL_DOWN)[:3, 3]
    table = SceneObject("table", (PlacedShape(Box((0.15, 0.15, 0.05))),), Pose((tip[0], tip[1], tip[2] - 0.05)))
    plant = Plant(Scene(tool="peg", friction=False, objects=(table,)))
    plant.reset(Q_TOOL_DOWN)
    F_push = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])  # [N] down on the table
    forces_world = []
    for k in range(2000):
        q, qd = plant.q, plant.qd
        J = arm.tool_jacobian(q)
        damping = -J.T @ (np.diag([40.0, 40.0, 40.0, 2.0, 2.0, 2.0]) @ (J @ qd))  # settles; no force at rest
        plant.step(arm.gravity(q) + J.T @ F_push + damping)
        if k >= 1000:
            forces_world.append(plant.sensor_pose()[:3, :3] @ plant.wrench_on_tool()[:3])
    touching = [c for c in plant.contacts() if {"tool_0", "obj_table_0"} == {c[0], c[1]}]
    assert touching, plant.contacts()
    assert np.max(np.abs(plant.qd)) < 1e-3
    weight = 0.2 * np.array([0, 0, -9.81])
    # The flange pushes the tool down with 20 N and holds its weight up. The contact solver
    # chatters by ~0.1 N between the peg face's contact points; its mean over 1 s is exact.
    np.testing.assert_allclose(np.mean(forces_world, axis=0), F_push[:3] - weight, atol=0.02)


def test_the_arm_touches_the_floor_but_not_itself():
    plant = Plant()
    plant.reset(np.radians([0, 45, -180, 0, 45, 0]))
    assert plant.contacts() == []  # qn: no link touches another or the floor
    plant.set_state(np.radians([0, -45, -135, 0, 0, 0]))  # shoulder down, forearm folded: the wrist is below the floor
    assert any("floor" in pair[:2] for pair in plant.contacts())
    deepest = plant.deepest_contact()
    assert deepest == min(plant.contacts(), key=lambda c: c[2])  # the same contact as the full list's minimum
    plant.set_state(np.radians([0, 45, -180, 0, 45, 0]))
    assert plant.deepest_contact() is None


def test_a_broken_world_file_names_the_file(tmp_path):
    path = tmp_path / "world.xml"
    path.write_text("<mujoco><worldbody><geom type='sphere'></worldbody></mujoco>")
    with pytest.raises(ModelError) as info:
        Plant(Scene(world_file=path))
    assert str(path) in str(info.value)


def test_duplicate_or_empty_objects_are_refused():
    ball = (PlacedShape(Sphere(0.05)),)
    with pytest.raises(ModelError, match="two objects are called 'a'"):
        Plant(Scene(objects=(SceneObject("a", ball), SceneObject("a", ball))))
    with pytest.raises(ModelError, match="no parts"):
        SceneObject("empty", ())
    with pytest.raises(ModelError, match="not an identifier"):
        SceneObject("two words", ball)

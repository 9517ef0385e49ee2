"""What is sent to Meshcat: the plant's colours, translucent obstacles and fainter shells, arrows, triads."""

from __future__ import annotations

import meshcat
import numpy as np
import pytest
import umsgpack
from meshcat.servers.tree import find_node

from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, Sphere
from cosmos_lang.plant.geoms import ARM_RGBA
from cosmos_lang.viz.geometry import initial_state, scene_view
from cosmos_lang.viz.meshcat_scene import (
    FORCE_SCALE_M_PER_N,
    HIDDEN_SCALE,
    ROOT,
    colour,
    draw_scene,
    place_state,
    shape_objects,
)
from cosmos_lang.viz.windows import StaticWindow


@pytest.fixture()
def drawn(scene_plan):
    window = StaticWindow()
    vis = meshcat.Visualizer(window=window)
    view = scene_view(scene_plan)
    draw_scene(vis, view)
    place_state(vis, initial_state(view))
    return window, view


def node(window, path: str):
    return find_node(window.tree, ["meshcat", ROOT, *path.split("/")])


def obj(window, path: str) -> dict:
    return umsgpack.unpackb(node(window, path).object)["object"]


def matrix(window, path: str) -> np.ndarray:
    return np.array(umsgpack.unpackb(node(window, path).transform)["matrix"], dtype=float).reshape(4, 4).T


def test_the_arm_is_the_plants_orange_and_obstacles_are_translucent_with_fainter_shells(drawn):
    window, _ = drawn
    assert colour(ARM_RGBA) == 0xED8C24
    link = obj(window, "link2/link2_0/g0")
    assert link["materials"][0]["color"] == 0xED8C24 and link["materials"][0]["opacity"] == 1.0
    part, shell = obj(window, "obstacles/ball/part_0/g0"), obj(window, "obstacles/ball/shell_0/g0")
    assert part["materials"][0]["transparent"] and 0.12 < part["materials"][0]["opacity"] < 1
    assert shell["materials"][0]["opacity"] == pytest.approx(0.12) and shell["materials"][0]["depthWrite"] is False
    assert shell["geometries"][0]["radius"] == pytest.approx(0.05 + 0.1)  # the ball's radius + its rho0
    fixture = obj(window, "fixtures/table/part_0/g0")
    assert fixture["materials"][0]["opacity"] == 1.0 and fixture["geometries"][0]["width"] == pytest.approx(0.8)


def test_bodies_obstacles_and_goals_are_where_the_scene_says(drawn):
    window, view = drawn
    state = initial_state(view)
    for name, T in state.bodies + state.obstacles:
        path = name if name in dict(state.bodies) else f"obstacles/{name}"
        np.testing.assert_allclose(matrix(window, path), T, atol=1e-6)
    for k, goal in enumerate(view.goals):
        assert obj(window, f"goals/goal_{k}")["object"]["type"] == "LineSegments"
        np.testing.assert_allclose(matrix(window, f"goals/goal_{k}"), goal.matrix(), atol=1e-6)
    assert np.allclose(matrix(window, "compliance")[:3, :3] / HIDDEN_SCALE, state.tool_point[:3, :3], atol=1e-3)


def test_the_force_arrow_starts_at_the_tool_point_along_the_force_5_mm_per_newton(scene_plan, drawn):
    window, view = drawn
    vis = meshcat.Visualizer(window=window)
    state = initial_state(view)
    force = np.array([0.0, 12.0, -16.0])  # 20 N
    place_state(vis, type(state)(state.bodies, state.obstacles, state.tool_point, state.setpoint, None, force))
    T = matrix(window, "force")
    np.testing.assert_allclose(T[:3, 3], state.tool_point[:3, 3], atol=1e-6)
    np.testing.assert_allclose(T[:3, 2], force / 20.0, atol=1e-6)
    assert matrix(window, "force/shaft")[2, 2] == pytest.approx(20.0 * FORCE_SCALE_M_PER_N, rel=1e-6)
    assert matrix(window, "force/head")[2, 3] == pytest.approx(0.1, rel=1e-6)


@pytest.mark.parametrize("shape, kinds", [(Box((0.1, 0.2, 0.3)), ["BoxGeometry"]), (Sphere(0.1), ["SphereGeometry"]),
                                          (Cylinder(0.1, 0.2), ["CylinderGeometry"]), (Cone(0.1, 0.2), ["CylinderGeometry"]),
                                          (Capsule(0.1, 0.2), ["SphereGeometry", "SphereGeometry", "CylinderGeometry"])])
def test_each_primitive_becomes_three_js_geometry_of_its_size(shape, kinds):
    parts = shape_objects(shape)
    assert [geometry.lower(None)["type"] for geometry, _ in parts] == kinds
    low = parts[-1][0].lower(None)
    if isinstance(shape, Cone):
        assert (low["radiusTop"], low["radiusBottom"], low["height"]) == (0.0, 0.1, 0.2)
        apex = parts[-1][1] @ np.array([0.0, 0.1, 0.0, 1.0])  # three.js: the top (apex) at +y
        np.testing.assert_allclose(apex[:3], [0.0, 0.0, 0.1], atol=1e-12)
    if isinstance(shape, Cylinder | Capsule):
        assert low["height"] == pytest.approx(0.4) and low["radiusTop"] == low["radiusBottom"] == 0.1


def points(window, path: str) -> np.ndarray:
    """(n, 3) the vertices of a Line / LineSegments node."""
    position = obj(window, path)["geometries"][0]["data"]["attributes"]["position"]
    return np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, position["itemSize"]).astype(float)


def test_the_floor_grid_lies_on_the_worlds_floor_under_all_the_arm_can_reach(drawn):
    import mujoco

    from cosmos_lang.resources import sim_file
    from cosmos_lang.viz.geometry import TOOL_BODY, body_poses

    window, view = drawn
    world = mujoco.MjModel.from_xml_path(str(sim_file("world.xml")))
    floor_z = float(world.geom("floor").pos[2])  # the plane MuJoCo puts the arm on
    major, minor = points(window, "floor/major"), points(window, "floor/minor")
    assert len(major) and len(minor) > len(major)
    np.testing.assert_allclose(np.r_[major, minor][:, 2], floor_z, atol=1e-6)
    half = np.abs(np.r_[major, minor][:, :2]).max()
    # the tool point over random configurations (joint limits): never outside the grid
    rng = np.random.default_rng(1)
    lower, upper = (np.array([getattr(link, k) for link in view.params.links]) for k in ("q_min_rad", "q_max_rad"))
    T_flange_point = view.tool.T_flange_tool_point.matrix()
    reach = max(np.hypot(*(body_poses(view.params, q)[TOOL_BODY] @ T_flange_point)[:2, 3])
                for q in rng.uniform(lower, upper, size=(2000, 6)))
    assert reach < half <= world.geom("floor").size[0]
    # meshcat's own 20 m grid, at z = 0 whatever the world, is hidden
    grid = [umsgpack.unpackb(p) for p in find_node(window.tree, ["Grid"]).properties]
    assert {"property": "visible", "value": False}.items() <= grid[-1].items()

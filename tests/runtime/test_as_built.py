"""The cell as a sweep's trial builds it (`runtime.build(as_built=)`): objects moved, fixtures of another friction."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cosmos_lang import compile_source
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang.plan import AsBuilt
from cosmos_lang.runtime.build import build

PROGRAM = """tool probe
start at qdown
fixture table box size(300 mm, 300 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm) friction 0.3
obstacle post sphere radius 30 mm at trans(300 mm, 300 mm, 300 mm)
move to trans(550 mm, -150 mm, 300 mm) * rotx(180 deg) speed 100 mm/s
"""


def _body_position(setup, name: str) -> np.ndarray:
    model = setup.plant.model
    return model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"obj_{name}")].copy()


def _geom(setup, name: str) -> int:
    return mujoco.mj_name2id(setup.plant.model, mujoco.mjtObj.mjOBJ_GEOM, f"obj_{name}_0")


def test_objects_are_built_where_the_trial_puts_them_and_the_controller_keeps_the_declared_pose():
    plan = compile_source(PROGRAM, "t.cos")
    moved = Pose((0.302, 0.3, 0.3))
    setup = build(plan, as_built=AsBuilt(poses={"post": moved, "table": Pose((0.55, -0.15, 0.227))}, friction={"table": 0.6}))
    assert _body_position(setup, "post") == pytest.approx([0.302, 0.3, 0.3])
    assert _body_position(setup, "table") == pytest.approx([0.55, -0.15, 0.227])
    assert setup.avoidance.obstacles[0].pose.position_m == pytest.approx((0.3, 0.3, 0.3))  # what the program knows
    assert setup.plant.model.geom_friction[_geom(setup, "table"), 0] == pytest.approx(0.6)
    with pytest.raises(ValueError, match="no still object or fixture named ghost"):
        build(plan, as_built=AsBuilt(poses={"ghost": moved}))


def test_a_fixtures_friction_decides_its_contacts():
    """MuJoCo mixes two geoms' friction by the larger unless one has priority: the table's 0.3 must win over the probe's 1."""
    setup = build(compile_source(PROGRAM, "t.cos"))
    model, data = setup.plant.model, mujoco.MjData(setup.plant.model)  # a scratch copy: the plant's state is its own
    table = _geom(setup, "table")
    assert model.geom_priority[table] > 0 and model.geom_friction[table, 0] == pytest.approx(0.3)
    data.qpos[:] = setup.plant.q
    mujoco.mj_forward(model, data)
    tip = next(i for i in range(model.nsite) if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, i) == "tool_point")
    z_tip = data.site_xpos[tip][2]  # raise the table's top (20 mm above its centre) 0.5 mm into the probe's tip
    model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "obj_table")][2] = z_tip - 0.02 + 0.0005
    mujoco.mj_forward(model, data)
    contacts = [data.contact[i] for i in range(data.ncon) if table in (data.contact[i].geom1, data.contact[i].geom2)]
    assert contacts and all(c.friction[0] == pytest.approx(0.3) for c in contacts)

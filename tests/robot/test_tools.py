"""Resized tools: the same design, the new dimensions, the tool point at the new tip."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.shapes import Cylinder, Sphere
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.robot.tools import sized_tool

PARAMS = load_arm_params()


def test_no_options_is_the_parameter_files_tool():
    assert sized_tool(PARAMS, "peg") is PARAMS.tool("peg")


def test_a_resized_peg_keeps_its_density_and_moves_its_tool_point():
    base = PARAMS.tool("peg")
    longer = sized_tool(PARAMS, "peg", length=0.15)
    [part] = longer.parts
    assert isinstance(part.shape, Cylinder) and part.shape.half_length_m == pytest.approx(0.075)
    assert longer.mass_properties()[0] == pytest.approx(1.5 * base.mass_properties()[0], rel=1e-12)
    assert longer.T_flange_tool_point.position_m == (0.0, 0.0, 0.15)
    # the model's tool point follows: 50 mm further along the approach axis than the 100 mm peg's
    q = PARAMS.configuration("qn")
    T_100, T_150 = Puma560("peg").tool_pose(q), Puma560(longer).tool_pose(q)
    np.testing.assert_allclose(T_150[:3, 3] - T_100[:3, 3], 0.05 * T_100[:3, 2], atol=1e-12)


def test_a_given_mass_is_split_by_volume():
    probe = sized_tool(PARAMS, "probe", length=0.2, tip=0.02, radius=0.005, mass=0.3)
    rod, ball = probe.parts
    assert isinstance(ball.shape, Sphere) and ball.pose.position_m[2] == pytest.approx(0.18)
    v_rod, v_ball = np.pi * 0.005**2 * 0.16, 4 / 3 * np.pi * 0.02**3
    assert ball.mass_kg / rod.mass_kg == pytest.approx(v_ball / v_rod, rel=1e-12)
    assert rod.mass_kg + ball.mass_kg == pytest.approx(0.3)


def test_impossible_sizes_and_unknown_options_are_model_errors():
    with pytest.raises(ModelError, match="cannot have"):
        sized_tool(PARAMS, "probe", length=0.03, tip=0.02)
    with pytest.raises(ModelError, match="no option"):
        sized_tool(PARAMS, "peg", tip=0.01)

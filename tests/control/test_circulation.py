"""The circulation of control/avoidance.py: a force across the repulsion that turns the wrist round an obstacle.

FIRAS alone stops a tool in front of an obstacle's face when its goal lies straight behind it (a local minimum);
validation/redundant_suite.py measures the Panda stopping 0.33 m short of a goal behind a box without it, and
reaching it with it. Here: the force itself, recovered from the torque (the Panda's J_tool^T has full column rank).
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control import avoidance_kernel as A
from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry import Box, PlacedShape, Pose
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.choice import built_in
from cosmos_lang.setpoints import ControllerConfig
from cosmos_lang.setpoints.obstacles import Obstacle, firas_force


@pytest.fixture(scope="module")
def panda():
    params = built_in("panda").model()
    arm = Arm("peg", params)
    q = params.configuration("ready")
    terms = OperationalSpaceController(arm, ControllerConfig()).evaluate_parameters(q)
    return arm, q, terms.J_tool


def _in_front(arm, q, off_centre_m):
    """A box 4 cm along +y from the tool point, its face across the way, its centre `off_centre_m` along x; its
    influence (4 cm) reaches the tool's link alone."""
    p = arm.tool_pose(q)[:3, 3]
    return Obstacle("crate", (PlacedShape(Box((0.05, 0.02, 0.05))),), Pose(tuple(p + [off_centre_m, 0.06, 0.03])), rho0_m=0.04)


def _force(J_tool, torque):
    return np.linalg.lstsq(J_tool[:3].T, torque, rcond=None)[0]


def test_the_force_runs_across_the_repulsion_round_the_nearer_edge(panda):
    arm, q, J_tool = panda
    box = _in_front(arm, q, -0.03)  # the centre to -x
    avoidance = Avoidance(arm, [box], ControllerConfig())
    assert avoidance.circulation  # on by default beyond 6 joints
    terms = avoidance.evaluate(q, 0.0)
    wrist = [row for row in terms.pairs[: terms.count] if row[A.PA_LINK] >= arm.dof - 2]
    assert len(wrist) == 1, "the box is within reach of the tool's link alone"
    pa = wrist[0][A.PA_PA : A.PA_PA + 3]
    goal = pa + [0.0, 0.3, 0.0]  # dead ahead, straight behind the box's face
    torque = np.zeros(arm.dof)
    avoidance.circulation_torque(terms, goal, J_tool, torque)
    F = _force(J_tool, torque)
    np.testing.assert_allclose(J_tool[:3].T @ F, torque, atol=1e-9)  # a force at the tool point, nothing else
    expected = sum(firas_force(r[A.PA_RHO], r[A.PA_RHO0], r[A.PA_ETA]) for r in wrist)
    assert np.linalg.norm(F) == pytest.approx(expected, rel=1e-9)  # the gain (1) times the repulsion
    normal = wrist[0][A.PA_PA : A.PA_PA + 3] - wrist[0][A.PA_PB : A.PA_PB + 3]
    assert abs(F @ normal) <= 1e-9 * np.linalg.norm(F) * np.linalg.norm(normal)  # across it
    # round the nearer edge: away from the box's centre, across the normal (here up and to +x: the link is level
    # with the box's top, 3 cm inside its +x side)
    centre = np.asarray(box.pose.position)
    away = (pa - centre) - ((pa - centre) @ normal) * normal / (normal @ normal)
    np.testing.assert_allclose(F / np.linalg.norm(F), away / np.linalg.norm(away), atol=1e-9)
    assert F[0] > 0 and F[2] > 0


def test_no_circulation_when_the_goal_is_on_the_links_side_or_when_turned_off(panda):
    arm, q, J_tool = panda
    box = _in_front(arm, q, -0.03)
    terms = Avoidance(arm, [box], ControllerConfig()).evaluate(q, 0.0)
    away = arm.tool_pose(q)[:3, 3] - [0.0, 0.3, 0.0]  # the goal behind the tool, away from the box
    torque = np.zeros(arm.dof)
    Avoidance(arm, [box], ControllerConfig()).circulation_torque(terms, away, J_tool, torque)
    assert not torque.any()
    off = Avoidance(arm, [box], ControllerConfig(obstacle_circulation=False))
    off.circulation_torque(terms, away + [0.0, 0.6, 0.0], J_tool, torque)
    assert not torque.any()


def test_the_puma_keeps_the_papers_firas():
    assert not Avoidance(Arm("peg"), [], ControllerConfig()).circulation
    assert Avoidance(Arm("peg"), [], ControllerConfig(obstacle_circulation=True)).circulation

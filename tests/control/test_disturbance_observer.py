"""The extended-state observer of the arm's model error (control/disturbance_observer.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.disturbance_observer import DisturbanceObserver
from cosmos_lang.control.osc import OperationalSpaceController, setpoint_row
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import realise
from cosmos_lang.plant.plant_spec import ModelVariation, PlantSpec, load_plant_spec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.robot.pinocchio_model import build_pinocchio_model
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.runtime.servo_loop import ServoLoop
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, TaskGains
from cosmos_lang.setpoints.compliance import Compliance

Q0 = np.radians((0, 45, -160, 0, 45, 0))
HEAVIER = replace(PlantSpec(), variation=ModelVariation(mass_fraction=0.1, com_offset_m=0.01))


def _hold(spec: PlantSpec, bandwidth: float | None, seconds: float = 1.5):
    """The arm held at Q0 (frictionless joints); returns (loop, plant, the last log line)."""
    arm = Puma560("peg")
    plant = Plant(realise(Scene(tool="peg", friction=False), spec, 3)[0])
    plant.reset(Q0)
    config = ControllerConfig(gains=TaskGains((100.0,) * 6, (20.0,) * 6), friction_compensation=False,
                              disturbance_observer_rad_s=bandwidth)
    controller = OperationalSpaceController(arm, config)
    loop = ServoLoop(plant, controller)
    row = setpoint_row(CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(Q0))))
    crow, state, out = controller.compliance_row(Compliance.position()), controller.new_state(None), np.zeros(controller.layout.OUT_SIZE)
    for k in range(int(seconds / loop.period_s)):
        loop.tick(k * loop.period_s, row, crow, state, out)
    return loop, plant, out


def test_heavier_links_sag_without_the_observer_and_not_with_it():
    _, _, without = _hold(HEAVIER, None)
    _, _, with_it = _hold(HEAVIER, 100.0)
    sag = lambda out: 1e3 * np.linalg.norm(out[K.O_ERR : K.O_ERR + 3])  # noqa: E731  [mm]
    assert sag(without) > 0.5
    assert sag(with_it) < 0.01


def test_the_estimate_is_the_gravity_the_model_misses():
    """At rest the compensation -A d^ is the gravity the model misses, g_plant(q) - g_model(q) of the arms
    without their tool (the sensor carries the tool): an independent pinocchio computation from the plant's
    drawn parameters."""
    loop, plant, _ = _hold(HEAVIER, 100.0)
    q = plant.q
    none = plant.scene.params.tool("none")
    g_plant = pin.computeGeneralizedGravity(*_model_and_data(plant.scene.params, none), q)
    g_model = pin.computeGeneralizedGravity(*_model_and_data(Puma560("peg").params, none), q)
    expected = g_plant - g_model
    observer = loop.observer
    compensation = observer.compensation(q)
    assert np.linalg.norm(expected) > 0.3  # a difference worth finding [N m]
    assert np.allclose(compensation, expected, atol=1e-3 * np.abs(expected).max() + 1e-4)


def _model_and_data(params, tool):
    model, _ = build_pinocchio_model(params, tool)
    return model, model.createData()


def test_on_the_ideal_plant_the_estimate_stays_near_zero():
    loop, _, _ = _hold(PlantSpec(), 100.0)
    assert np.abs(loop.observer.compensation(Q0)).max() < 0.05  # [N m]: the sensed tool is no model error


def test_a_bandwidth_beyond_the_servo_rate_is_refused():
    with pytest.raises(ValueError, match="too high"):
        DisturbanceObserver(Puma560("peg"), 800.0, 0.001)


def test_the_compensation_is_bounded():
    observer = DisturbanceObserver(Puma560("peg"), 100.0, 0.001, limit_fraction=0.1)
    observer.update(Q0)
    observer.d = np.full(6, 1e4)  # an absurd estimate
    assert np.all(np.abs(observer.compensation(Q0)) <= 0.1 * Puma560("peg").torque_limit + 1e-12)


def test_stiction_does_not_stall_an_arm_with_the_observer():
    """Program 01 on a plant with the realistic preset's model errors (+-10 % masses, +-30 % friction, ...):
    with the observer it reaches every goal (a plain observer, learning at rest too, left it 11.8 mm
    from `qn`: it read the stiction's hold as a disturbance and cancelled the command)."""
    from pathlib import Path

    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.runtime.executor import Executor

    plan = compile_file(Path(__file__).parents[2] / "programs" / "01_first_move.cos")
    plan = replace(plan, controller=replace(plan.controller, disturbance_observer_rad_s=100.0))
    spec = replace(PlantSpec(), variation=load_plant_spec("realistic").variation)  # its model errors, exact sensors
    result, _ = Executor(plan, plant_spec=spec, seed=1).run()
    assert str(result.status) == "success", result.message


def _run_with_observer(program: str, plant_spec, seed: int = 1):
    from pathlib import Path

    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.runtime.executor import Executor

    plan = compile_file(Path(__file__).parents[2] / "programs" / program)
    plan = replace(plan, controller=replace(plan.controller, disturbance_observer_rad_s=100.0))
    result, _ = Executor(plan, plant_spec=plant_spec, seed=seed).run()
    return result


def test_the_observer_learns_only_where_the_compensated_friction_is_the_arm_s():
    """Program 07 on the ideal plant with the observer: the spiral search drags the peg slowly over the block,
    its joints creeping and chattering through the rest band, where the command's Coulomb term and the arm's
    friction disagree. Learning on every joint not stuck, joint 2 learnt -21 N m in 0.2 s; holding on every
    joint in the rest band, it still learnt -3.2 N m chattering above it; either way the peg, once over the
    hole, was pushed sideways into its wall and the 40 N guard tripped. Learning only where the Coulomb term
    is the model's full friction along the motion, the peg drops in."""
    result = _run_with_observer("07_spiral_search.cos", PlantSpec())
    assert str(result.status) == "success", result.message


def test_a_press_held_short_by_stiction_is_integrated_up():
    """Program 04 on the realistic plant, seed 1, with the observer: after touching the table at 3 N the
    joints stand still in contact, and their stiction, up to 30 % above the model's, takes up what the force
    loop adds: the press stood at 3.3 N when the force loop integrated only within 30 % (+ 1 N) of its goal.
    Integrating in contact too, it reaches the program's 9-11 N."""
    result = _run_with_observer("04_surface_following.cos", load_plant_spec("realistic"))
    assert str(result.status) == "success", result.message

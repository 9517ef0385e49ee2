"""Step-response experiments: the operational-space controller and the baselines, same steps.

From each configuration, from rest, the setpoint jumps by 5 cm along a world
axis or 10 deg about one, with kp = 100 s^-2 and kv = 20 s^-1 (critically
damped, wn = 10 rad/s); the tool point's response is compared with the ideal
unit-mass response (`step_response.py`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from cosmos_lang.control.baselines import JointPD, TransposeJacobianPD
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant import Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.torque_loop import run_torque_law
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import CartesianSample, TaskGains, TaskSpace
from cosmos_lang.validation.plant_choice import controller_arm, controller_config, current, plant_of
from cosmos_lang.validation.step_response import StepDeviation, step_deviation, step_target

TOOL = "peg"
KP_1_S2, KV_1_S = 100.0, 20.0
WN_RAD_S = np.sqrt(KP_1_S2)
DURATION_S = 1.0  # the ideal response is within 0.05 % of the step by then
SETTLE_S = 0.3  # [s] on a plant that is not its model: the start held this long before the step

# Non-singular configurations spread over the workspace [deg]: every scaled eigenvalue of
# J A^-1 J^T is above 0.007 / kg, three times the blending threshold, all around the base.
CONFIGURATIONS_DEG = (
    (0, 45, -160, 0, 45, 0),
    (30, 60, -150, 20, -40, 10),
    (-40, 30, -170, -30, 60, 0),
    (60, 20, -130, 45, 50, -30),
    (-70, 70, -140, -60, -50, 45),
    (90, 50, -160, 0, 50, 90),
    (120, 55, -175, -45, 40, 20),
    (-100, 35, -150, 60, -70, 0),
)
REDUNDANT_CONFIGURATIONS_DEG = (CONFIGURATIONS_DEG[0], CONFIGURATIONS_DEG[3], CONFIGURATIONS_DEG[4], CONFIGURATIONS_DEG[7])


@dataclass(frozen=True)
class StepSet:
    """The steps of one experiment and their worst figures."""

    deviations: tuple[StepDeviation, ...]

    @property
    def main(self) -> float:
        return max(d.main for d in self.deviations)

    @property
    def cross(self) -> float:
        return max(d.cross for d in self.deviations)

    @property
    def final_position_error_m(self) -> float:
        """The largest position error at the end of a translation step [m]."""
        return max((d.final_position_error_m for d in self.deviations if d.axis < 3), default=float("nan"))

    @property
    def saturated(self) -> int:
        return sum(d.saturated for d in self.deviations)


def osc_steps(
    configurations_deg: Iterable,
    axes: Iterable[int] = range(6),
    *,
    friction: bool,
    servo_rate_hz: float = 1000.0,
    parameter_rate_hz: float = 250.0,
    task: TaskSpace = TaskSpace.POSE,
    coulomb_slew_1_s: float | None = None,
) -> StepSet:
    """Steps with the operational-space controller (friction compensation on iff the plant has friction).

    `coulomb_slew_1_s`: the Coulomb term slew-limited (`ControllerConfig`, off by default), for docs/controller.md.
    """
    arm = controller_arm(TOOL)
    plant = plant_of(Scene(tool=TOOL, friction=friction))
    config = controller_config(
        task=task,
        gains=TaskGains((KP_1_S2,) * 6, (KV_1_S,) * 6),
        servo_rate_hz=servo_rate_hz,
        parameter_rate_hz=parameter_rate_hz,
        friction_compensation=friction,
        coulomb_slew_1_s=coulomb_slew_1_s,
    )
    controller = OperationalSpaceController(arm, config)
    settle_s = 0.0 if current()[0].is_ideal else SETTLE_S  # off the ideal plant: held and the sensor zeroed first
    controlled = (0, 1, 2) if task is TaskSpace.POSITION else (0, 1, 2, 3, 4, 5)
    results = []
    for q_deg in configurations_deg:
        q0 = np.radians(q_deg)
        T0 = arm.tool_pose(q0)
        for axis in axes:
            plant.reset(q0)
            goal = CartesianSample.at_rest(Pose.from_matrix(step_target(T0, axis)))
            trace = run_two_rate(plant, controller, goal, DURATION_S, settle_s=settle_s)
            results.append(
                step_deviation(T0, axis, trace.time_s, trace.position_m, trace.rotation, WN_RAD_S, trace.saturated.any(), controlled)
            )
    return StepSet(tuple(results))


def baseline_steps(
    configurations_deg: Iterable, law: Callable[..., object], axes: Iterable[int] = range(6), *, friction: bool = False
) -> StepSet:
    """The same steps with a baseline torque law (`TransposeJacobianPD` or `JointPD`)."""
    arm = Arm(TOOL)
    plant = plant_of(Scene(tool=TOOL, friction=friction))
    limit = arm.torque_limit
    results = []
    for q_deg in configurations_deg:
        q0 = np.radians(q_deg)
        T0 = arm.tool_pose(q0)
        for axis in axes:
            plant.reset(q0)
            controller = law(arm, q0, step_target(T0, axis), KP_1_S2, KV_1_S)
            times, q_log, tau_log = run_torque_law(plant, controller.torque, DURATION_S)
            poses = np.array([arm.tool_pose(q) for q in q_log])
            saturated = bool(np.any(np.abs(tau_log) >= limit - 1e-9))
            results.append(step_deviation(T0, axis, times, poses[:, :3, 3], poses[:, :3, :3], WN_RAD_S, saturated))
    return StepSet(tuple(results))


BASELINES = {"J^T kp (no Lambda)": TransposeJacobianPD, "joint PD on IK target": JointPD}

"""The two-rate control loop (Khatib 1987, section 10, figure 2) on the simulated arm.

Each servo tick reads the joint state, evaluates the parameters if their
period has come round (from that same measurement), computes the torque and
holds it on the plant for one servo period. The plant steps at its own
timestep (1 ms); the servo period must be a whole number of plant steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence, Union

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.osc import CREEP_RATE_RAD_S, STATIC_RATE_RAD_S, OperationalSpaceController, setpoint_row, table_rows
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant.plant import Plant
from cosmos_lang.runtime.servo_loop import ServoLoop
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, GoalAttraction
from cosmos_lang.setpoints.obstacles import Obstacle

Setpoint = Union[CartesianSample, GoalAttraction]
SetpointSource = Union[Setpoint, CartesianTable, Callable[[float], Setpoint]]


@dataclass(frozen=True, eq=False)
class Trace:
    """What happened at each servo tick (arrays indexed by tick)."""

    time_s: np.ndarray  # (n,) since the start of the run
    q_rad: np.ndarray  # (ticks, joints) measured
    qd_rad_s: np.ndarray  # (ticks, joints)
    tau_Nm: np.ndarray  # (ticks, joints) commanded, after saturation
    tau_unsaturated_Nm: np.ndarray  # (ticks, joints)
    saturated: np.ndarray  # (n,) bool
    position_m: np.ndarray  # (n, 3) tool point
    rotation: np.ndarray  # (n, 3, 3)
    error: np.ndarray  # (n, 6) [x_d - x; rotation vector of R_d R^T]
    wrench: np.ndarray  # (n, 6) sensed, robot on environment, compliance frame [N, N m]
    selection: np.ndarray  # (n, 6) per compliance axis: 1 position, 0 force
    obstacle_torque_Nm: np.ndarray  # (ticks, joints) the avoidance torques applied
    parameter_ticks: np.ndarray  # (n,) bool: parameters were evaluated at this tick
    clearance_m: np.ndarray  # (n, obstacles) each obstacle's smallest distance to the arm at the last evaluation
    state: np.ndarray  # the servo state after the last tick (to carry into the next segment)


def _row_table(setpoint: SetpointSource, tick_times_s: np.ndarray) -> np.ndarray | None:
    """The kernel rows of the ticks at `tick_times_s` (one row: the same for every tick); None for a callable."""
    if isinstance(setpoint, (CartesianSample, GoalAttraction)):
        return setpoint_row(setpoint)[None, :]
    if isinstance(setpoint, CartesianTable):
        rows = table_rows(setpoint)
        at_rest = rows[-1].copy()  # after the table ends: hold its last pose, at rest
        at_rest[K.R_V : K.R_A + 6] = 0.0
        rows = np.vstack([rows, at_rest])
        index = np.searchsorted(setpoint.times_s, tick_times_s + 1e-12, side="right") - 1
        index = np.where(tick_times_s > setpoint.times_s[-1] + 1e-12, len(rows) - 1, np.maximum(index, 0))
        return np.ascontiguousarray(rows[index])
    return None


def _tick_rows(setpoint: SetpointSource, table: np.ndarray | None) -> Callable[[int, float], np.ndarray]:
    """The kernel row for tick k at time t, from `_row_table`'s table (None: the callable's sample at t)."""
    if table is None:
        return lambda k, t: setpoint_row(setpoint(t))
    if len(table) == 1:
        row = table[0]
        return lambda k, t: row
    return lambda k, t: table[k]


def _settle(loop: ServoLoop, controller, plant: Plant, settle_s: float, compliance, state, task_time_s: float):
    """Hold where the arm is, tare, and (with a disturbance observer, which sees an unmodelled payload
    only once the sensor is zeroed) hold again until still: (the servo state, the task time after it)."""
    hold = setpoint_row(CartesianSample.at_rest(Pose.from_matrix(controller.arm.tool_pose(loop.interface.angles()))))
    crow = controller.compliance_row(Compliance.position())
    state = controller.new_state(compliance) if state is None else state
    out = np.empty(controller.layout.OUT_SIZE)

    def hold_still(at_least_s: float) -> None:
        nonlocal task_time_s
        ticks, most = int(round(at_least_s / loop.period_s)), int(round((at_least_s + 1.0) / loop.period_s))
        for k in range(most):
            loop.tick(task_time_s, hold, crow, state, out)
            task_time_s += loop.period_s
            if k + 1 >= ticks and loop.interface.resting_rate() <= STATIC_RATE_RAD_S:
                return

    hold_still(settle_s)
    reading = loop.interface.reading
    if loop.interface.resting_rate() <= CREEP_RATE_RAD_S:  # still moving after all that: no tare
        controller.tare(controller.evaluate_parameters(reading.q_rad), reading.q_rad, np.zeros_like(reading.q_rad), reading.wrench, state)
    if loop.observer is not None:
        hold_still(settle_s)
    return state, task_time_s


def run_two_rate(
    plant: Plant,
    controller: OperationalSpaceController,
    setpoint: SetpointSource,
    duration_s: float,
    *,
    compliance: Compliance | None = None,
    state: np.ndarray | None = None,
    avoidance: Avoidance | None = None,
    scene_obstacles: Sequence[Obstacle] | None = None,
    task_time_s: float = 0.0,
    before_step: Callable[[int, float], None] | None = None,
    settle_s: float = 0.0,
) -> Trace:
    """Run the controller on the plant for `duration_s` from the plant's current state and time.

    `compliance` selects force or position per axis (default: position everywhere); `state`
    carries the servo state of a previous segment; `avoidance` adds the obstacles' and the joint
    limits' potentials. The moving ones of `scene_obstacles` (default: the avoidance's) move in
    the simulation on the task's clock, which reads `task_time_s` at the first tick.
    `before_step(k, t)` is called before each plant step (the simulation's own doings:
    disturbances). `settle_s` > 0: first hold the pose the arm is at for that long (longer, up to
    1 s more, until it is still) and zero the wrist sensor, as a program's start does; the trace
    begins after it, its clock at 0 (a plant that is not its model sags at first, docs/plant.md).
    """
    loop = ServoLoop(plant, controller, avoidance, scene_obstacles)
    if settle_s > 0:
        state, task_time_s = _settle(loop, controller, plant, settle_s, compliance, state, task_time_s)
    n = int(round(duration_s / loop.period_s))
    time_s = np.arange(n) * loop.period_s
    compliance_row = controller.compliance_row(compliance or Compliance.position())
    state = controller.new_state(compliance) if state is None else state
    clearance = np.full((n, len(loop.clearance_m)), np.inf)
    L, dof = controller.layout, controller.arm.dof
    log = np.empty((n, L.OUT_SIZE))  # one complete line per tick, written by the servo kernel
    saturated, parameter_ticks = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    table = _row_table(setpoint, time_s)
    if table is not None and before_step is None and loop.burst_ready:  # the ticks between evaluations compiled
        loop.run_ticks(task_time_s, table, len(table) > 1, compliance_row, state, log, saturated, parameter_ticks)
    else:
        rows, tick = _tick_rows(setpoint, table), loop.tick  # hot loop: bind once
        for k in range(n):
            t = k * loop.period_s
            hook = (lambda k=k, t=t: before_step(k, t)) if before_step is not None else None
            saturated[k], parameter_ticks[k] = tick(task_time_s + t, rows(k, t), compliance_row, state, log[k], hook)
            clearance[k] = loop.clearance_m
    return Trace(
        time_s=time_s,
        q_rad=log[:, L.O_Q : L.O_Q + dof],
        qd_rad_s=log[:, L.O_QD : L.O_QD + dof],
        tau_Nm=log[:, K.O_TAU : K.O_TAU + dof],
        tau_unsaturated_Nm=log[:, L.O_RAW : L.O_RAW + dof],
        saturated=saturated,
        position_m=log[:, K.O_POS : K.O_POS + 3],
        rotation=log[:, K.O_ROT : K.O_ROT + 9].reshape(n, 3, 3),
        error=log[:, K.O_ERR : K.O_ERR + 6],
        wrench=log[:, K.O_WRENCH : K.O_WRENCH + 6],
        selection=log[:, K.O_SEL : K.O_SEL + 6],
        obstacle_torque_Nm=log[:, L.O_OBST : L.O_OBST + dof],
        parameter_ticks=parameter_ticks,
        clearance_m=clearance,
        state=state,
    )

"""Singular configurations (Khatib 1987, section 8): start in, pass through, stop near each.

The PUMA 560 has three: the wrist (q5 = 0: joints 4 and 6 aligned), the elbow
(q3 = -87.3 deg: the arm stretched, a3 and d4 in line) and the shoulder (the
wrist centre 0.15005 m from the z0 axis, on the cylinder of the shoulder
offset). For each, three joint-space paths (minimum jerk, then a hold) are
turned into Cartesian references x_d(t) = G(q_ref(t)), x_d_d = J q_d_ref,
x_dd_d = J q_dd_ref + J_dot q_d_ref: feasible motions that start in, cross,
or stop near the singular configuration. The controller tracks them in the
full pose task; we record the torques (bounded, continuous, finite) and the
tracking error in the directions that stay controllable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.plant import Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import CartesianTable, ControllerConfig
from cosmos_lang.setpoints.profiles import TimeScaling
from cosmos_lang.validation.plant_choice import controller_arm, controller_config, plant_of

TOOL = "peg"
MOVE_S, HOLD_S = 2.0, 0.5
# A translational direction counts as singular when J_v's singular value along it is below this
# fraction of the largest: there the task is released to the joint-space damping.
SINGULAR_RATIO = 0.15

# (name, start [deg], end [deg])
CASES = (
    ("wrist: start in", (0, 45, -160, 0, 0, 0), (20, 55, -150, 10, 20, -10)),
    ("wrist: pass through", (-15, 40, -165, -10, -20, 10), (15, 50, -155, 10, 20, -10)),
    ("wrist: stop near", (0, 45, -160, 0, 25, 0), (10, 50, -150, 0, 1, 0)),
    ("elbow: start in", (0, 30, -87.3, 0, 40, 0), (10, 40, -110, 10, 50, 0)),
    ("elbow: pass through", (0, 30, -75, 0, 40, 0), (0, 30, -100, 0, 40, 0)),
    ("elbow: stop near", (0, 30, -110, 0, 40, 0), (0, 30, -88.3, 0, 40, 0)),
    ("shoulder: start in", (0, 91.35, -90, 0, 40, 0), (20, 75, -100, 10, 50, 0)),
    ("shoulder: pass through", (0, 80, -90, 0, 40, 0), (0, 100, -90, 0, 40, 0)),
    ("shoulder: stop near", (0, 75, -90, 0, 40, 0), (0, 90.35, -90, 0, 40, 0)),
)


@dataclass(frozen=True)
class SingularityResult:
    name: str
    peak_torque_ratio: float  # max_i,t |Gamma_i| / limit_i, before saturation
    max_torque_step_ratio: float  # max_i,t |Gamma_i(t+1) - Gamma_i(t)| / limit_i (continuity)
    nan_count: int
    tracking_error_m: float  # max position error outside the singular direction(s)
    min_sigma_1_kg: float  # smallest eigenvalue of the scaled J A^-1 J^T met on the way


def joint_path_reference(arm: Arm, q_start, q_end, times_s: np.ndarray) -> tuple[CartesianTable, np.ndarray]:
    """The tool-point reference of a minimum-jerk joint path, and the path itself (n, 6)."""
    timing = TimeScaling("minimum_jerk", MOVE_S, 1.0, 1.0)
    s, sd, sdd = timing.evaluate(times_s)
    dq = np.asarray(q_end) - np.asarray(q_start)
    q_ref = q_start + np.outer(s, dq)
    model, data, frame = arm.model, arm.model.createData(), arm.frame_ids.tool_point
    n = len(times_s)
    positions, rotations = np.empty((n, 3)), np.empty((n, 3, 3))
    velocities, accelerations = np.empty((n, 6)), np.empty((n, 6))
    for k in range(n):
        qd, qdd = sd[k] * dq, sdd[k] * dq
        pin.forwardKinematics(model, data, q_ref[k], qd, qdd)
        placement = pin.updateFramePlacement(model, data, frame)
        positions[k], rotations[k] = placement.translation, placement.rotation
        velocities[k] = pin.getFrameVelocity(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).vector
        accelerations[k] = pin.getFrameClassicalAcceleration(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).vector
    return CartesianTable(times_s, positions, rotations, velocities, accelerations), q_ref


def controllable_error(arm: Arm, q_ref: np.ndarray, error_m: np.ndarray) -> np.ndarray:
    """|position error| with its component along near-singular translational directions removed."""
    out = np.empty(len(q_ref))
    for k, (q, e) in enumerate(zip(q_ref, error_m)):
        U, sv, _ = np.linalg.svd(arm.tool_jacobian(q)[:3])
        for u, value in zip(U.T, sv):
            if value < SINGULAR_RATIO * sv[0]:
                e = e - (u @ e) * u
        out[k] = np.linalg.norm(e)
    return out


def run_case(name: str, start_deg, end_deg, *, friction: bool = True, config: ControllerConfig | None = None) -> SingularityResult:
    arm = controller_arm(TOOL)
    controller = OperationalSpaceController(arm, config or controller_config(friction_compensation=friction))
    plant = plant_of(Scene(tool=TOOL, friction=friction))
    q_start, q_end = np.radians(start_deg), np.radians(end_deg)
    times = np.arange(0.0, MOVE_S + HOLD_S, plant.timestep_s)
    reference, q_ref = joint_path_reference(arm, q_start, q_end, times)
    plant.reset(q_start)
    trace = run_two_rate(plant, controller, reference, MOVE_S + HOLD_S)
    ticks = np.searchsorted(times, trace.time_s)
    tau = trace.tau_unsaturated_Nm
    limit = arm.torque_limit
    finite = np.isfinite(tau).all(axis=1)
    sigma = min(controller.evaluate_parameters(q).sigma[0] for q in q_ref[::50])
    return SingularityResult(
        name=name,
        peak_torque_ratio=float(np.nanmax(np.abs(tau) / limit)),
        max_torque_step_ratio=float(np.nanmax(np.abs(np.diff(tau, axis=0)) / limit)),
        nan_count=int((~finite).sum() + (~np.isfinite(trace.q_rad)).any(axis=1).sum()),
        tracking_error_m=float(controllable_error(arm, q_ref[ticks], trace.error[:, :3]).max()),
        min_sigma_1_kg=float(sigma),
    )


def run_all(friction: bool = True) -> list[SingularityResult]:
    return [run_case(name, start, end, friction=friction) for name, start, end in CASES]

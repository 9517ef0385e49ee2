"""Inverse kinematics of the tool point: Levenberg-Marquardt on the pose error (pinocchio).

For any arm. The PUMA's closed form (`analytic_ik.py`) seeds it where it applies (an arm of the PUMA's
kinematic shape: 6 joints, standard DH, its spherical wrist); another arm (the Panda, 7 joints) is
seeded from where it is, then its named configurations, then a fixed set of random configurations.
From a seed nearby, the damped steps converge to the solution nearest it: for a redundant arm, the
one that continues the current posture.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin

from cosmos_lang.errors import CosmosError
from cosmos_lang.robot.analytic_ik import puma_solutions, spherical_wrist
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.params import DHConvention

MAX_STEP_RAD = 0.3  # a Newton step larger than this leaves the region where the linearisation holds
RANDOM_SEEDS = 24  # for an arm without the closed form: this many configurations within the limits ...
RANDOM_SEED = 15  # ... drawn from this seed (the same for every call: a check gives the same answer twice)


def has_closed_form(arm: Arm) -> bool:
    """Whether the PUMA's closed-form inverse kinematics applies to `arm` (its kinematic shape)."""
    params = arm.params
    return (params.dof == 6 and params.convention is DHConvention.STANDARD
            and spherical_wrist(tuple(link.alpha_rad for link in params.links[3:6])))


def _pose_error(model, data, frame, q, target: pin.SE3) -> np.ndarray:
    """Position error [m] and rotation-vector error [rad], both in world axes."""
    pin.forwardKinematics(model, data, q)
    current = pin.updateFramePlacement(model, data, frame)
    return np.concatenate([target.translation - current.translation, pin.log3(target.rotation @ current.rotation.T)])


def inverse_kinematics(
    arm: Arm, T_world_tool: np.ndarray, q_seed_rad, *, tolerance: float = 1e-10, max_iterations: int = 200,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Joint angles [rad] near `q_seed_rad` that put the tool point at `T_world_tool` (4, 4).

    Damped Newton steps whose damping adapts to progress (Levenberg-Marquardt),
    capped in size and kept within `bounds` (low, high) [rad] (default: the joint limits). Raises
    `CosmosError` if the error does not fall below `tolerance` (norm of [m, rad]) from this seed.
    """
    model, data, frame = arm.model, arm.model.createData(), arm.frame_ids.tool_point
    target = pin.SE3(np.asarray(T_world_tool, dtype=float))
    low, high = (arm.q_min, arm.q_max) if bounds is None else bounds
    q = np.clip(np.array(q_seed_rad, dtype=float), low, high)
    error = _pose_error(model, data, frame, q, target)
    cost, damping = float(error @ error), 1e-3
    for _ in range(max_iterations):
        if np.sqrt(cost) < tolerance:
            return q
        J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        step = np.linalg.solve(J.T @ J + damping * np.eye(model.nv), J.T @ error)
        norm = np.linalg.norm(step)
        if norm > MAX_STEP_RAD:
            step *= MAX_STEP_RAD / norm
        q_trial = np.clip(q + step, low, high)
        error_trial = _pose_error(model, data, frame, q_trial, target)
        cost_trial = float(error_trial @ error_trial)
        if cost_trial < cost:
            q, error, cost, damping = q_trial, error_trial, cost_trial, max(damping / 3.0, 1e-9)
        else:
            damping = min(damping * 4.0, 1e3)
            pin.forwardKinematics(model, data, q)  # leave data at q for the next Jacobian
            pin.updateFramePlacement(model, data, frame)
    if np.sqrt(cost) < tolerance:
        return q
    raise CosmosError(f"inverse kinematics did not converge (pose error {np.sqrt(cost):.2e})")


def configuration_seeds(arm: Arm) -> list[np.ndarray]:
    """Seeds covering the PUMA's eight arm/elbow/wrist configurations around its named poses; for another
    arm, its named configurations and RANDOM_SEEDS configurations within its limits."""
    if not has_closed_form(arm):
        rng = np.random.default_rng(RANDOM_SEED)
        named = [np.array(q) for q in arm.params.configurations_rad.values()]
        return named + [rng.uniform(arm.q_min, arm.q_max) for _ in range(RANDOM_SEEDS)]
    seeds = [arm.named(name) for name in ("qn", "qr", "qs", "qz")]
    for q1, (q2, q3), q5 in itertools.product((0.0, np.pi), ((0.8, -3.0), (0.8, 0.0), (2.3, -3.0), (2.3, 0.0)), (0.8, -0.8)):
        seeds.append(np.array([q1, q2, q3, 0.0, q5, 0.0]))
    return seeds


def closed_form_seeds(arm: Arm, T_world_tool: np.ndarray, q_near_rad) -> list[np.ndarray]:
    """The closed-form solutions for `T_world_tool` within the limits, nearest `q_near_rad` first ([] for an arm
    the PUMA's closed form does not apply to)."""
    if not has_closed_form(arm):
        return []
    q0 = arm.named("qn")
    T_6_tool = np.linalg.inv(arm.fkine(q0)) @ arm.tool_pose(q0)
    T_world_6 = np.asarray(T_world_tool, dtype=float) @ np.linalg.inv(T_6_tool)
    margin = 1e-9  # a pose made at a joint limit must not lose its solution to rounding
    solutions = [np.clip(q, arm.q_min, arm.q_max) for q in puma_solutions(arm.params, T_world_6, arm.q_min - margin, arm.q_max + margin)]
    return sorted(solutions, key=lambda q: float(np.linalg.norm(q - np.asarray(q_near_rad))))


def reach(arm: Arm, T_world_tool: np.ndarray, q_seed_rad, *, tolerance: float = 1e-9) -> np.ndarray | None:
    """Joint angles for `T_world_tool`: from the seed if it converges there, else the closed-form
    solution nearest the seed (polished numerically); None if there is none within the limits. For an
    arm without the closed form: from the seed, then `configuration_seeds` (None: none converged)."""
    def seeds():  # lazily: the first usually converges
        yield np.asarray(q_seed_rad, dtype=float)
        if has_closed_form(arm):
            closed_form = closed_form_seeds(arm, T_world_tool, q_seed_rad)
            if not closed_form:
                return  # the closed form is exact: no solution within the limits, so none at all
            yield from closed_form
        yield from configuration_seeds(arm)

    for seed in seeds():
        try:
            return inverse_kinematics(arm, T_world_tool, seed, tolerance=tolerance, max_iterations=120)
        except CosmosError:
            continue
    return None

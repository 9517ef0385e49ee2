"""A Cartesian path followed by an arm without a closed-form IK (the Panda): the joint path, numerically.

The PUMA's branch follower (`branch.PathFollower`) continues one of its eight
closed-form solutions; a redundant arm has a continuum of them (its self-motion),
and which one it takes is the controller's null space's choice. What the compile-time
check can state for it is whether *some* continuous joint path keeps within a range:
each sample of the path is solved by damped Newton steps (`ik.inverse_kinematics`)
from the previous sample's joints, confined to the range. From a seed that near, the
steps converge to the nearest solution (the least joint motion, as the controller's
dynamically consistent inverse moves the joints with the null space at rest), and a
joint that meets the range's edge is held there while the other joints take up the
motion (as the null space's joint-limit potential does, Khatib 1987 eq. (47) in the
null space, `ControllerConfig.null_space_joint_limits`). So a path is refused only
when no nearby joint path keeps within the range: a limit the redundancy cannot avoid.

Sampling: steps on the path parameter s in [0, 1], halved until the solve converges
and no joint moves more than MAX_STEP_RAD in a step (so the continuation cannot jump
to a distant solution), doubled again after each accepted step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from cosmos_lang.errors import CosmosError
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.branch import MAX_STEP_RAD, BranchPath
from cosmos_lang.robot.ik import reach, inverse_kinematics

FIRST_STEP = 1.0 / 32.0  # of the path parameter, and the largest step taken
MIN_STEP = 1e-5  # of the path parameter: a step this small that still fails is where the range ends
SAME_M = 1e-7  # [m, rad] a seed this near the start pose is on it (the arm is there)
TOLERANCE = 1e-9  # [m, rad] of each sample's solve
ITERATIONS = 40  # per sample: from the previous sample's joints, a few are enough
UNBOUNDED_RAD = 4.0 * np.pi  # the range "past the limits" a joint path is followed in, to see where it crosses


@dataclass(frozen=True, eq=False)
class Stretch:
    """The joint path within one range, from its first sample up to where it could go no further."""

    path: BranchPath
    stopped: bool  # the range ends before the path does (the path itself is `path.end_s` long)


class NumericPathFollower:
    """The joint path along `pose_at(s)` ((n,) -> (n, 4, 4) T_world_tool) for `arm`, by continuation."""

    def __init__(self, arm: Arm, pose_at: Callable[[np.ndarray], np.ndarray]):
        self.arm, self.pose_at = arm, pose_at

    def start(self, q_near_rad) -> np.ndarray | None:
        """The configuration the path starts from: `q_near_rad` if the tool is at the start pose there, else the
        nearest solution of the start pose within the joint limits (None if the IK finds none)."""
        q_near = np.asarray(q_near_rad, dtype=float)
        T_start = self.pose_at(np.zeros(1))[0]
        T_near = self.arm.tool_pose(q_near)
        if np.max(np.abs(T_near - T_start)) < SAME_M:
            return q_near
        return reach(self.arm, T_start, q_near)

    def follow(self, q_from_rad, s_from: float, low: np.ndarray, high: np.ndarray) -> Stretch:
        """The joint path from `q_from_rad` at `s_from` towards s = 1, every sample within [low, high]."""
        s_list, q_list = [float(s_from)], [np.asarray(q_from_rad, dtype=float)]
        s, q, h = float(s_from), q_list[0], FIRST_STEP
        while s < 1.0:
            s_next = min(1.0, s + h)
            q_next = self._solve(s_next, q, low, high)
            if q_next is None or np.max(np.abs(q_next - q)) > MAX_STEP_RAD:
                if h <= MIN_STEP:
                    return Stretch(BranchPath(np.array(s_list), np.array(q_list), s, ()), True)
                h *= 0.5
                continue
            s, q = s_next, q_next
            s_list.append(s)
            q_list.append(q)
            h = min(2.0 * h, FIRST_STEP)
        return Stretch(BranchPath(np.array(s_list), np.array(q_list), 1.0, ()), False)

    def unbounded(self) -> tuple[np.ndarray, np.ndarray]:
        """A range wide enough to follow a joint path past the limits."""
        return self.arm.q_min - UNBOUNDED_RAD, self.arm.q_max + UNBOUNDED_RAD

    def _solve(self, s: float, q_seed: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray | None:
        try:
            return inverse_kinematics(self.arm, self.pose_at(np.array([s]))[0], q_seed, tolerance=TOLERANCE,
                                      max_iterations=ITERATIONS, bounds=(low, high))
        except CosmosError:
            return None


def joined(first: BranchPath, second: BranchPath) -> BranchPath:
    """One path of `first` and its continuation `second` (which starts at `first`'s last sample)."""
    return BranchPath(np.concatenate([first.s, second.s[1:]]), np.concatenate([first.q_rad, second.q_rad[1:]]),
                      second.end_s, ())

"""Compile-time checks against the physical world: reach, joint limits, obstacles' influence.

They catch at compile time what would otherwise fail on the (simulated)
robot: a goal the arm cannot reach, a straight path that turns a joint past
its limit on the way (`lang.joint_paths`), or a goal the obstacles' repulsion
would never let it reach.
"""

from __future__ import annotations

import numpy as np

from dataclasses import dataclass

from cosmos_lang.geometry.distance import capsule_distance, point_signed_distance
from cosmos_lang.geometry.distance_shapes import kind_and_dims
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang.joint_paths import JointLimitHit, PathLimits
from cosmos_lang.robot.ik import has_closed_form, reach
from cosmos_lang.robot.arm import Arm
from cosmos_lang.setpoints.obstacles import Obstacle
from cosmos_lang.setpoints.task import ControllerConfig


@dataclass(frozen=True)
class Approach:
    """A straight path's closest approach to an obstacle: its distance [m], the point on the path, the point on the obstacle."""

    obstacle: Obstacle
    distance_m: float  # < 0: the path runs into it (how deep its deepest point is)
    on_path_m: np.ndarray
    on_obstacle_m: np.ndarray


class World:
    """The arm and the static obstacles a program declares, for checking its goals and paths.

    `seed` is the arm's configuration where the last checked motion left it: the
    start of the next one's branch, and the IK's first guess for its goal.
    """

    def __init__(self, arm: Arm, start_q: np.ndarray, controller: ControllerConfig | None = None):
        self.arm, self.obstacles, self.seed = arm, [], np.array(start_q, dtype=float)
        self._local: list[tuple[Obstacle, int, np.ndarray, np.ndarray, np.ndarray]] = []
        self._limits = PathLimits(arm, controller)

    def add_obstacle(self, obstacle: Obstacle) -> None:
        self.obstacles.append(obstacle)
        if obstacle.moving:
            return  # where it will be depends on the time the arm gets there: not checked here
        for part in obstacle.parts:
            kind, dims, _ = kind_and_dims(part.shape)
            T = obstacle.pose.matrix() @ part.pose.matrix()
            self._local.append((obstacle, kind, np.array(dims), T[:3, :3].copy(), T[:3, 3].copy()))

    def reach(self, pose: Pose) -> np.ndarray | None:
        """Joint angles that put the tool point at `pose`, or None if the arm cannot."""
        q = reach(self.arm, pose.matrix(), self.seed)
        if q is not None:
            self.seed = q  # the next goal is most likely near this one
        return q

    def path_joint_limits(self, start: Pose | None, goal: Pose, q_start_rad=None) -> JointLimitHit | None:
        """Where the straight-line motion from `start` to `goal` turns a joint past its limit (or into the
        controller's margin of it), on the branch the arm is on; None if it does not.

        The arm starts at `q_start_rad` (default: `seed`; `start` None: the pose of those joints), or at its
        solution of `start` nearest them. A motion that passes leaves `seed` where its path ends, on the same
        branch, as the controller would take the arm there. A goal out of reach is None: `reach` says why.
        """
        q_near = self.seed if q_start_rad is None else np.asarray(q_start_rad, dtype=float)
        if start is None:
            start = Pose.from_matrix(self.arm.tool_pose(q_near))
        hit, q_end = self._limits.check(start, goal, q_near)
        if q_end is not None:
            self.seed = q_end
        return hit

    def why_unreachable(self, pose: Pose) -> tuple[str, str]:
        """What keeps the arm from `pose`, in words: (message detail, hint)."""
        if not has_closed_form(self.arm):
            return self._why_unreachable_numeric(pose)
        q0 = np.zeros(self.arm.dof)
        T_6_tool = np.linalg.inv(self.arm.fkine(q0)) @ self.arm.tool_pose(q0)
        wrist_m = (pose.matrix() @ np.linalg.inv(T_6_tool))[:3, 3]
        links = self.arm.params.links
        shoulder_m = np.array([0.0, 0.0, links[0].d_m])
        offset_m = links[2].d_m  # the shoulder offset, sideways
        r = float(np.linalg.norm(wrist_m - shoulder_m))
        reach_m = links[1].a_m + float(np.hypot(links[3].d_m, links[2].a_m))
        span_m = float(np.sqrt(max(r**2 - offset_m**2, 0.0)))
        if span_m > reach_m:
            return (
                f"its wrist would be {span_m:.2f} m from the shoulder; the arm reaches {reach_m:.2f} m",
                "check the frame and its units; the shoulder is at (0, 0, "
                f"{links[0].d_m * 1e3:.0f}) mm in the world frame",
            )
        return (
            "the position is within reach, but not with this orientation within the joint limits",
            "turn the frame (a tool pointing down is rotx(180 deg)), or approach from another side",
        )

    def _why_unreachable_numeric(self, pose: Pose) -> tuple[str, str]:
        """`why_unreachable` for an arm without the closed form: the distance from its shoulder (joint 2)
        against the longest the chain from there to the tool point can stretch (the sum of its segments)."""
        q = np.zeros(self.arm.dof)
        origins = list(self.arm.joint_origins(q)) + [self.arm.tool_pose(q)[:3, 3]]
        shoulder_m = origins[1]
        longest_m = float(sum(np.linalg.norm(b - a) for a, b in zip(origins[1:], origins[2:])))
        r = float(np.linalg.norm(pose.position - shoulder_m))
        if r > longest_m:
            return (f"the tool point would be {r:.2f} m from the shoulder; the arm reaches at most {longest_m:.2f} m",
                    "check the frame and its units; the shoulder is at (" + ", ".join(f"{1e3 * v:.0f}" for v in shoulder_m)
                    + ") mm in the world frame")
        return ("no configuration within the joint limits puts the tool there (the inverse kinematics tried from "
                "the current configuration, the named ones and 24 others)",
                "turn the frame (a tool pointing down is rotx(180 deg)), or bring the target nearer the arm's middle")

    def influence(self, point_m: np.ndarray) -> tuple[Obstacle, float] | None:
        """The nearest static obstacle whose influence distance contains the point, and the distance."""
        nearest = None
        for obstacle, kind, dims, R, p in self._local:
            d = float(point_signed_distance(kind, dims, R.T @ (point_m - p))[0])
            if d < obstacle.rho0_m and (nearest is None or d < nearest[1]):
                nearest = (obstacle, d)
        return nearest

    def path_influence(self, start: Pose, goal: Pose) -> Approach | None:
        """The closest approach of the tool point's straight path to a static obstacle, if inside its influence.

        Exact, not sampled: the distance from the segment to each primitive is minimised
        over the whole segment (`capsule_distance` with a zero radius).
        """
        a, b = np.asarray(start.position, dtype=float), np.asarray(goal.position, dtype=float)
        closest = None
        for obstacle, kind, dims, R, p in self._local:
            rho, *pair = capsule_distance(a, b, 0.0, kind, dims, R, p)
            if rho < obstacle.rho0_m and (closest is None or rho < closest.distance_m):
                closest = Approach(obstacle, float(rho), np.array(pair[0:3]), np.array(pair[3:6]))
        return closest


def describe_point(point: np.ndarray) -> str:
    return "(" + ", ".join(f"{1e3 * v:.0f}" for v in point) + ") mm"



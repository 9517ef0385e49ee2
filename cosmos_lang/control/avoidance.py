"""Obstacle avoidance and joint-limit potentials: the arrays the compiled kernels work on.

How FIRAS composes with the motion task (Khatib 1987, section 10): every link
is a point set (its capsules, the tool's parts as capsules around them). For
each link and obstacle within the influence distance, the potential's force
-dV/drho n acts at the link's closest point p and enters as the torque
J_p^T (-dV/drho n), added to Gamma = J^T F + N^T Gamma_0 without passing
through Lambda. For the end effector this is the paper's "the obstacle
forces add to the operational forces"; for the other links it is the same
through their own Jacobians. The goal stays an attractive pole with
velocity saturation (`GoalAttraction`), so the arm moves through clutter fast
and safe without a path planner; near an obstacle the repulsion grows as
1/rho^5 and stops the approach before contact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from cosmos_lang.control import avoidance_kernel as A
from cosmos_lang.control.velocity_products import tree_arrays
from cosmos_lang.geometry.distance_shapes import kind_and_dims
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cylinder, PlacedShape, Sphere
from cosmos_lang.robot.kinematic_tree import T_last_body_flange, distal_in_body
from cosmos_lang.robot.arm import Arm
from cosmos_lang.setpoints.obstacles import Obstacle, eta_for
from cosmos_lang.setpoints.task import ControllerConfig

MAX_PAIRS = 256
PoseSource = Callable[[Obstacle, float], tuple[Pose, np.ndarray]]  # (obstacle, t) -> (pose, twist [v; w])


def _capsule_rows(link_index: int, T_body_shape: np.ndarray, placed: PlacedShape) -> list[float]:
    """A link shape as a capsule in its joint frame: capsules as they are, tool solids around them."""
    shape = placed.shape
    if isinstance(shape, (Capsule, Cylinder)):
        radius, half = shape.radius_m, shape.half_length_m  # a cylinder inside its capsule
    elif isinstance(shape, Sphere):
        radius, half = shape.radius_m, 0.0
    elif isinstance(shape, Box):
        radius, half = float(np.linalg.norm(shape.half_extents_m[:2])), shape.half_extents_m[2]
    else:
        raise TypeError(f"link shapes are capsules, cylinders, spheres or boxes, not {type(shape).__name__}")
    a = T_body_shape @ np.array([0.0, 0.0, -half, 1.0])
    b = T_body_shape @ np.array([0.0, 0.0, half, 1.0])
    return [float(link_index), *a[:3], *b[:3], radius]








@dataclass(frozen=True, eq=False)
class AvoidanceTerms:
    """The parameter level's avoidance terms: pairs within reach, evaluated at (q_c, t_c)."""

    q_rad: np.ndarray
    time_s: float
    pairs: np.ndarray  # (MAX_PAIRS, pair_size(n)), the first `count` rows valid
    count: int
    clearance_m: np.ndarray  # (n obstacles,) smallest link distance (inf: beyond the broad phase)


def null_space_torque(terms_packed: np.ndarray, T_NTA: int, T_AINV: int, n: int, torque: np.ndarray, out: np.ndarray) -> None:
    """out += N^T torque = (N^T A) (A^-1 torque), from the parameter level's terms (control/kernel_layout.py):
    a torque the task does not feel (the dynamically consistent null space, Khatib 1987 section 7)."""
    NTA = terms_packed[T_NTA : T_NTA + n * n].reshape(n, n)
    A_inv = terms_packed[T_AINV : T_AINV + n * n].reshape(n, n)
    out += NTA @ (A_inv @ torque)


class Avoidance:
    """FIRAS potentials of `obstacles` on every link of `arm`, and the joint-limit potential."""

    def __init__(self, arm: Arm, obstacles: Sequence[Obstacle], config: ControllerConfig | None = None, margin_m: float = 0.02):
        config = config if config is not None else ControllerConfig()
        self.arm, self.obstacles, self.margin_m = arm, tuple(obstacles), margin_m
        self.placements = np.ascontiguousarray(tree_arrays(arm.model)[0])
        rows = []
        for i, link in enumerate(arm.params.links):
            rows += [_capsule_rows(i, distal_in_body(link, s.pose), s) for s in link.shapes]
        T_flange = T_last_body_flange(arm.params)
        rows += [_capsule_rows(arm.dof - 1, T_flange @ s.pose.matrix(), s) for s in arm.tool.parts]
        self.capsules = np.array(rows, dtype=float).reshape(-1, A.CAP_SIZE)
        local = []
        for k, obstacle in enumerate(self.obstacles):
            for part in obstacle.parts:
                kind, dims, bound = kind_and_dims(part.shape)
                local.append((k, kind, dims, part.pose.matrix(), bound))
        self._local = local
        self._static = None if any(o.moving for o in self.obstacles) else self.primitives_at(0.0)
        # the joint-limit potential: rho0 = the zone; at a fifth of it, a fraction of the torque limit
        zone = config.joint_limit_zone_rad
        self.q_min, self.q_max = arm.q_min, arm.q_max
        self.limit_rho0 = zone
        self.limit_eta = np.array([eta_for(config.joint_limit_torque_fraction * t, zone / 5.0, zone) for t in arm.torque_limit])
        self.enabled_limits = config.joint_limit_avoidance
        spare_joints = arm.dof > 6
        self.links_in_null_space = (spare_joints if config.null_space_link_avoidance is None
                                    else bool(config.null_space_link_avoidance))
        self.circulation = spare_joints if config.obstacle_circulation is None else bool(config.obstacle_circulation)
        self.circulation_gain = config.obstacle_circulation_gain

    def primitives_at(self, t_s: float, pose_of: PoseSource | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(primitive rows, obstacle rows) at time `t_s`: every primitive posed in the world.

        `pose_of(obstacle, t_s)` gives a moving obstacle's (pose, twist) as the controller knows it
        (a tracker's estimate); None: its scripted trajectory.
        """
        prims = np.zeros((len(self._local), A.PR_SIZE))
        obst = np.zeros((len(self.obstacles), A.OB_SIZE))
        poses = [pose_of(o, t_s) if pose_of is not None and o.moving else o.pose_at(t_s) for o in self.obstacles]
        for k, (obstacle, (pose, twist)) in enumerate(zip(self.obstacles, poses)):
            obst[k, A.OB_ETA], obst[k, A.OB_RHO0] = obstacle.eta, obstacle.rho0_m
            obst[k, A.OB_V : A.OB_V + 3], obst[k, A.OB_W : A.OB_W + 3] = twist[:3], twist[3:]
            obst[k, A.OB_O : A.OB_O + 3] = pose.position
        for row, (k, kind, dims, T_obj_part, bound) in zip(prims, self._local):
            T = poses[k][0].matrix() @ T_obj_part
            row[A.PR_OBST], row[A.PR_KIND], row[A.PR_DIMS : A.PR_DIMS + 3] = k, kind, dims
            row[A.PR_R : A.PR_R + 9], row[A.PR_P : A.PR_P + 3] = T[:3, :3].ravel(), T[:3, 3]
            row[A.PR_BOUND] = bound
        return prims, obst

    def evaluate(self, q_rad: np.ndarray, t_s: float, pose_of: PoseSource | None = None) -> AvoidanceTerms:
        """The parameter level: distances, closest points, normals and J_p^T n of the pairs in reach."""
        q = np.array(q_rad, dtype=float)
        pairs, clearance = np.empty((MAX_PAIRS, A.pair_size(self.arm.dof))), np.empty(len(self.obstacles))
        if not self.obstacles:  # no pair, no clearance: what firas_pairs returns then, without compiling it (6 s)
            return AvoidanceTerms(q, t_s, pairs, 0, clearance)
        prims, obst = self._static if self._static is not None else self.primitives_at(t_s, pose_of)
        count = A.firas_pairs(q, self.placements, self.capsules, prims, obst, self.margin_m, pairs, clearance)
        return AvoidanceTerms(q, t_s, pairs, int(count), clearance)

    def torque(self, q_rad: np.ndarray, t_s: float, terms: AvoidanceTerms | None, out: np.ndarray,
               null_out: np.ndarray | None = None) -> None:
        """The servo level: out = FIRAS torques at the fresh q plus the joint-limit torques [N m].

        With `links_in_null_space`, `null_out` gets the repulsion of the links before the wrist (the
        servo loop passes it through the null space, `null_space_torque`) and `out` the rest.
        """
        out[:] = 0.0
        if null_out is not None:
            null_out[:] = 0.0
        if terms is not None and terms.count:
            dt = t_s - terms.time_s
            if null_out is not None and self.links_in_null_space:
                # the pairs come link by link (firas_pairs): those of the links before the wrist (the last two) first
                split = int(np.count_nonzero(terms.pairs[: terms.count, A.PA_LINK] < self.arm.dof - 2))
                A.firas_torque(q_rad, terms.q_rad, dt, terms.pairs[:split], split, null_out)
                A.firas_torque(q_rad, terms.q_rad, dt, terms.pairs[split:], terms.count - split, out)
            else:
                A.firas_torque(q_rad, terms.q_rad, dt, terms.pairs, terms.count, out)
        if self.enabled_limits:
            A.joint_limit_torque(q_rad, self.q_min, self.q_max, self.limit_rho0, self.limit_eta, out)

    def circulation_torque(self, terms: AvoidanceTerms | None, goal_m: np.ndarray, J_tool: np.ndarray, out: np.ndarray) -> None:
        """out += the torque of a force tangent to the obstacles the wrist is repelled by, while its goal is behind them.

        FIRAS is a local method: a goal straight behind an obstacle's face is a minimum of the potential, where the
        repulsion balances the attraction and the arm stops short. Where a wrist link (the last two, repelled
        through the task) is repelled and the goal lies behind the obstacle, a force of `circulation_gain` times
        the repulsion, across it, turns the tool round the obstacle (a vortex field, De Luca and Oriolo 1994; for
        manipulators Haddadin et al. 2010's circular fields): away from the obstacle's centre across the normal,
        round the nearer edge, which for a convex obstacle is the shorter way. (Following the goal's side instead
        held the Panda's wrist in front of validation/avoidance.py's composite, or ran it into the bar.) A link
        exactly in line with the centre along the normal has no nearer edge and gets none. It acts at the tool
        point (J_tool's rows).
        """
        if terms is None or not terms.count or not self.circulation:
            return
        _, obst = self._static if self._static is not None else self.primitives_at(terms.time_s)
        force_tool = np.zeros(3)
        wrist = self.arm.dof - 2  # the last two links: those repelled through the task (links_in_null_space)
        for row in terms.pairs[: terms.count]:
            if int(row[A.PA_LINK]) < wrist:
                continue
            force = A.firas_force(row[A.PA_RHO], row[A.PA_RHO0], row[A.PA_ETA])
            if force <= 0.0:
                continue
            pa, pb = row[A.PA_PA : A.PA_PA + 3], row[A.PA_PB : A.PA_PB + 3]
            normal = pa - pb
            length = np.linalg.norm(normal)
            if length <= 0.0:
                continue
            normal /= length
            to_goal = goal_m - pa
            if to_goal @ normal >= 0.0:
                continue  # the goal is on the link's side: the repulsion does not hold it back
            centre = obst[int(row[A.PA_OBST]), A.OB_O : A.OB_O + 3]
            across = (pa - centre) - ((pa - centre) @ normal) * normal  # round the nearer edge
            size = np.linalg.norm(across)
            if size > 0.0:
                force_tool += self.circulation_gain * force * across / size
        out += J_tool[:3].T @ force_tool


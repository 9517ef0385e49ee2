"""A Cartesian path followed on the arm's configuration branch: the joint path the arm would take.

An operational-space controller tracks the tool pose along the path; the joints
move continuously from where they are. So at every point of the path they take
the closed-form solution (`analytic_ik`) that continues the previous sample, not
any solution: the nearest one, each joint unwrapped by whole turns to its
previous angle (a joint runs past +-180 deg as the arm's would).

Sampling, on the path parameter s in [0, 1], refined until between any two
neighbouring samples
- no joint moves more than MAX_STEP_RAD. Distinct solutions of one pose are far
  apart (a wrist flip turns joints 4 and 6 by pi, a shoulder flip joint 1 by
  about pi), so with steps this small the nearest solution is the continuation;
- a joint cannot go beyond what the samples show by more than OVERSHOOT_RAD:
  between samples h apart a joint leaves the chord by at most |q''| h^2 / 8, with
  q'' from the second difference of the neighbouring samples.
Where a step of MIN_STEP still turns a joint more than MAX_STEP_RAD, the path
passes (all but) through a singularity: the joint rates there are unbounded and
a real controller leaves the path; the sample is kept and the place recorded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from cosmos_lang.robot.analytic_ik import puma_branch_table, puma_solutions
from cosmos_lang.robot.arm import Arm

MAX_STEP_RAD = np.radians(1.0)  # [rad] the most a joint may turn between neighbouring samples
OVERSHOOT_RAD = np.radians(0.01)  # [rad] the most a joint may go beyond the samples between two of them
MIN_STEP = 1e-7  # of the path parameter: finer than this, a fast-turning joint is a singularity
INITIAL_SAMPLES = 33
SAME_RAD = 1e-6  # [rad] a seed this near a solution of the start pose is that solution (the arm is there)
BISECTIONS = 40  # a limit crossing is located to 2^-40 of the step it falls in


@dataclass(frozen=True, eq=False)
class BranchPath:
    """A path's joint angles on one branch: `q_rad[k]` at `s[k]`, from s = 0 to `end_s`."""

    s: np.ndarray  # (n,) increasing
    q_rad: np.ndarray  # (n, 6)
    end_s: float  # 1.0, or the last sample before the path leaves the arm's reach
    singular_s: tuple[float, ...]  # where the branch turned a joint faster than MIN_STEP could follow

    @property
    def complete(self) -> bool:
        return self.end_s == 1.0


@dataclass(frozen=True, eq=False)
class Exit:
    """Where a branch first leaves the bounds: `joint` (0-based) at path parameter `s`, crossing `bound_rad`."""

    joint: int
    s: float
    q_rad: np.ndarray  # (6,) the joints just past the crossing
    bound_rad: float


def _unwrapped(candidates: np.ndarray, q_near: np.ndarray) -> np.ndarray:
    """Each candidate's angles shifted by whole turns to the nearest of `q_near`'s."""
    return q_near + np.mod(candidates - q_near + np.pi, 2.0 * np.pi) - np.pi


def nearest(candidates: np.ndarray, q_near: np.ndarray) -> np.ndarray | None:
    """The solution among `candidates` (8, 6), NaN rows absent, nearest `q_near` once unwrapped; None if there is none."""
    found = candidates[np.isfinite(candidates[:, 0])]
    if not len(found):
        return None
    found = _unwrapped(found, q_near)
    return found[int(np.argmin(np.linalg.norm(found - q_near, axis=1)))]


class PathFollower:
    """The closed-form solutions along `pose_at(s)` ((n,) -> (n, 4, 4) T_world_tool) for `arm`."""

    def __init__(self, arm: Arm, pose_at: Callable[[np.ndarray], np.ndarray]):
        q0 = np.zeros(arm.dof)
        self.arm, self.pose_at = arm, pose_at
        self._T_tool_6 = np.linalg.inv(np.linalg.inv(arm.fkine(q0)) @ arm.tool_pose(q0))

    def solutions(self, s: np.ndarray) -> np.ndarray:
        """(n, 8, 6) every branch's solution at each path parameter of `s`."""
        return puma_branch_table(self.arm.params, self.pose_at(np.asarray(s, dtype=float)) @ self._T_tool_6)

    def initial(self) -> tuple[np.ndarray, np.ndarray]:
        """(s, the solutions there) of the first, uniform sampling of the path (its ends included)."""
        s = np.linspace(0.0, 1.0, INITIAL_SAMPLES)
        return s, self.solutions(s)

    def start(self, q_near_rad, at_start: np.ndarray | None = None) -> np.ndarray | None:
        """The configuration the path starts from: `q_near_rad` if it is a solution of the start pose, else the
        start pose's solution within the joint limits nearest it (None if it has none). `at_start`: the start
        pose's solutions (8, 6), if known."""
        q_near = np.asarray(q_near_rad, dtype=float)
        same = nearest(self.solutions(np.zeros(1))[0] if at_start is None else at_start, q_near)
        if same is not None and np.max(np.abs(same - q_near)) < SAME_RAD:
            return same
        T_world_6 = self.pose_at(np.zeros(1))[0] @ self._T_tool_6
        within = puma_solutions(self.arm.params, T_world_6, self.arm.q_min, self.arm.q_max)
        return min(within, key=lambda q: float(np.linalg.norm(q - q_near))) if within else None

    def follow(self, q_start_rad, initial: tuple[np.ndarray, np.ndarray] | None = None) -> BranchPath:
        """The branch through `q_start_rad` (a solution of the start pose) along the whole path, or up to where it
        leaves reach. `initial`: the first sampling (`initial()`), if already made."""
        s, table = self.initial() if initial is None else initial
        q, singular, first = np.empty((len(s), self.arm.dof)), set(), 0
        q[0] = q_start_rad
        while True:
            end = self._track(table, q, first)
            coarse = self._coarse(s, q, end)
            h = np.diff(s)
            singular.update(float(s[k]) for k in coarse[h[coarse] <= MIN_STEP])
            if end < len(s) - 1:  # where the reach ends: located as finely as the rest
                coarse = np.union1d(coarse, [end])
            coarse = coarse[h[coarse] > MIN_STEP]
            if not len(coarse):
                break
            new_s = (s[coarse, None] + h[coarse, None] * np.array([0.25, 0.5, 0.75])).ravel()
            order = np.argsort(np.concatenate([s, new_s]), kind="stable")
            s = np.concatenate([s, new_s])[order]
            table = np.concatenate([table, self.solutions(new_s)])[order]
            q_all = np.full((len(s), self.arm.dof), np.nan)
            q_all[: coarse[0] + 1] = q[: coarse[0] + 1]  # the samples up to the first refined step stand
            q, first = q_all, int(coarse[0])
        return BranchPath(s[: end + 1], q[: end + 1], float(s[end]), tuple(sorted(singular)))

    def _track(self, table: np.ndarray, q: np.ndarray, first: int) -> int:
        """Fill q[first + 1:] by continuation from q[first]; the index of the last sample within reach.

        Each step takes the solution nearest the previous one. Vectorised: a branch's slot is followed
        as far as it stays the nearest (everywhere but near a singularity), then the nearest is taken again.
        """
        k, n = first, len(table)
        while k < n - 1:
            step = nearest(table[k + 1], q[k])
            if step is None:
                return k
            q[k + 1] = step
            slot = int(np.nanargmin(np.linalg.norm(_unwrapped(table[k + 1], step) - step, axis=1)))
            run = table[k + 2 :, slot]  # the slot onwards, unwrapped step by step from where the nearest put it
            run = step + np.cumsum(np.mod(np.diff(np.vstack([step, run]), axis=0) + np.pi, 2.0 * np.pi) - np.pi, axis=0)
            previous = np.vstack([step, run[:-1]])
            distance = np.linalg.norm(_unwrapped(table[k + 2 :], previous[:, None, :]) - previous[:, None, :], axis=2)
            own = distance[:, slot]
            kept = np.isfinite(own) & (own <= np.nanmin(np.where(np.isfinite(distance), distance, np.inf), axis=1))
            m = len(kept) if kept.all() else int(np.argmin(kept))
            q[k + 2 : k + 2 + m] = run[:m]
            k += 1 + m
        return n - 1

    @staticmethod
    def _coarse(s: np.ndarray, q: np.ndarray, end: int) -> np.ndarray:
        """The steps up to sample `end` (each by the index of its first sample) too coarse to trust."""
        h, dq = np.diff(s[: end + 1]), np.diff(q[: end + 1], axis=0)
        bad = np.max(np.abs(dq), axis=1) > MAX_STEP_RAD if len(h) else np.zeros(0, dtype=bool)
        if len(h) > 1:  # |q''| h^2 / 8 per step, q'' from the second difference around either end of it
            rate = dq / h[:, None]
            q_dd = np.max(np.abs(2.0 * np.diff(rate, axis=0) / (h[1:] + h[:-1])[:, None]), axis=1)
            overshoot = np.zeros(len(h))
            overshoot[:-1] = np.maximum(overshoot[:-1], q_dd * h[:-1] ** 2 / 8.0)
            overshoot[1:] = np.maximum(overshoot[1:], q_dd * h[1:] ** 2 / 8.0)
            bad |= overshoot > OVERSHOOT_RAD
        return np.flatnonzero(bad)

    def first_exit(self, path: BranchPath, low: np.ndarray, high: np.ndarray) -> Exit | None:
        """The first point of `path` where a joint leaves [low, high], located by bisection; None if it never does."""
        outside = np.any((path.q_rad < low) | (path.q_rad > high), axis=1)
        if not outside.any():
            return None
        k = int(np.argmax(outside))
        if k == 0:
            q = path.q_rad[0]
        else:
            a, b, q_a, q = path.s[k - 1], path.s[k], path.q_rad[k - 1], path.q_rad[k]
            for _ in range(BISECTIONS):
                m = 0.5 * (a + b)
                q_m = nearest(self.solutions(np.array([m]))[0], q_a)
                if q_m is not None and not np.any((q_m < low) | (q_m > high)):
                    a, q_a = m, q_m
                else:
                    b, q = m, (q if q_m is None else q_m)
            k_s = b
        excess = np.maximum(low - q, q - high)
        joint = int(np.argmax(excess))
        bound = float(high[joint] if q[joint] > high[joint] else low[joint])
        return Exit(joint, 0.0 if k == 0 else float(k_s), q, bound)

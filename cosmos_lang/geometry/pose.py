"""`Pose`: an immutable rigid transform (position [m], unit quaternion w-x-y-z)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosmos_lang.geometry.transforms import matrix_from_quat, quat_from_matrix, rotx, roty, rotz


@dataclass(frozen=True)
class Pose:
    """T_parent_child as a value: where the child frame is, seen from the parent."""

    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat_wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        # plain floats, no numpy: poses are made every servo tick (moving obstacles), so this stays cheap
        try:
            p = tuple(float(v) for v in self.position_m)
            q = tuple(float(v) for v in self.quat_wxyz)
        except (TypeError, ValueError):
            raise ValueError("a Pose needs 3 position coordinates and 4 quaternion components") from None
        if len(p) != 3 or len(q) != 4:
            raise ValueError("a Pose needs 3 position coordinates and 4 quaternion components")
        norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
        if not math.isfinite(norm) or norm < 1e-9:
            raise ValueError(f"the quaternion ({', '.join(f'{v:g}' for v in q)}) has no direction (its norm is 0)")
        sign = -1.0 if q[0] < 0 else 1.0  # one representative per rotation, so equal poses compare equal
        object.__setattr__(self, "position_m", p)
        object.__setattr__(self, "quat_wxyz", tuple(sign * v / norm for v in q))

    @classmethod
    def from_stored(cls, position_m, quat_wxyz) -> Pose:
        """The pose with these fields as a `Pose` wrote them (to JSON): kept bit for bit, so a pose read back
        equals the pose written (normalising a unit quaternion again moves the last bit of one in three).
        A quaternion that is not such a normal form (not unit, w < 0) is normalised as the constructor does."""
        pose = cls(position_m, quat_wxyz)
        stored = tuple(float(v) for v in quat_wxyz)
        if stored[0] >= 0.0 and all(abs(a - b) <= 4e-16 for a, b in zip(stored, pose.quat_wxyz)):
            object.__setattr__(pose, "quat_wxyz", stored)
        return pose

    @classmethod
    def from_matrix(cls, T: np.ndarray) -> Pose:
        T = np.asarray(T, dtype=float)
        return cls(tuple(T[:3, 3]), tuple(quat_from_matrix(T[:3, :3])))

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) R_parent_child (a new array each time)."""
        # computed once per quaternion: the runtime asks a compliance frame's rotation every servo tick
        cached = self.__dict__.get("_rotation")
        if cached is None or cached[0] != self.quat_wxyz:
            cached = (self.quat_wxyz, matrix_from_quat(self.quat_wxyz))
            object.__setattr__(self, "_rotation", cached)
        return cached[1].copy()

    @property
    def position(self) -> np.ndarray:
        """(3,) p_parent_child [m]."""
        return np.array(self.position_m)

    def matrix(self) -> np.ndarray:
        """(4, 4) homogeneous T_parent_child."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.position_m
        return T

    def __matmul__(self, other: Pose) -> Pose:
        """T_a_c = T_a_b @ T_b_c."""
        return Pose.from_matrix(self.matrix() @ other.matrix())

    def inverse(self) -> Pose:
        return Pose.from_matrix(np.linalg.inv(self.matrix()))


POSE_AXES = ("x", "y", "z", "rx", "ry", "rz")


def deviated(pose: Pose, offsets: dict[str, float]) -> Pose:
    """`pose` moved by `offsets` (axis -> [m] or [rad], POSE_AXES; missing axes 0), all along the world's axes.

    The translation adds (x, y, z) to the position; the rotation Rz(rz) Ry(ry) Rx(rx) turns the pose
    about its own origin. For the small deviations of a tolerance the order hardly matters; it is
    fixed so that a draw gives one pose.
    """
    unknown = set(offsets) - set(POSE_AXES)
    if unknown:
        raise ValueError(f"unknown axes {sorted(unknown)}: a pose deviates along {', '.join(POSE_AXES)}")
    d = {axis: float(offsets.get(axis, 0.0)) for axis in POSE_AXES}
    turn = rotz(d["rz"]) @ roty(d["ry"]) @ rotx(d["rx"])
    T = pose.matrix()
    T[:3, :3] = turn[:3, :3] @ T[:3, :3]
    T[:3, 3] += (d["x"], d["y"], d["z"])
    return Pose.from_matrix(T)

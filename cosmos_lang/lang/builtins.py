"""The language's built-in functions: name -> (arity, argument kinds, constructor).

An argument kind is a unit dimension (the argument must be a quantity of it, passed as its SI
number), "vector" (an axis: 3 plain numbers, passed as an array), "frame" (passed as its Pose) or
"any" (the value itself). A constructor raises ValueError for a value it cannot take; the checker
reports that at the call.
"""

from __future__ import annotations

import math

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import exp_so3
from cosmos_lang.geometry.transforms import rotx, roty, rotz, rpy_matrix
from cosmos_lang.lang import units as U
from cosmos_lang.lang.values import Frame, Joints, Quantity


def _matrix_pose(T: np.ndarray) -> Frame:
    return Frame(Pose.from_matrix(T))


def _axis_angle(axis: np.ndarray, angle: float) -> Frame:
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        raise ValueError("the axis has no direction")
    T = np.eye(4)
    T[:3, :3] = exp_so3(axis / norm * angle)
    return Frame(Pose.from_matrix(T))


def _trans(x, y, z) -> Frame:
    return Frame(Pose((x, y, z)))


def _rpy(roll, pitch, yaw) -> Frame:
    """Fixed-axis roll about x, then pitch about y, then yaw about z: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(roll, pitch, yaw)
    return _matrix_pose(T)


def _quat(w, x, y, z) -> Frame:
    return Frame(Pose((0.0, 0.0, 0.0), (w, x, y, z)))


def _same_dim(name):
    def make(a, b):
        if not (isinstance(a, Quantity) and isinstance(b, Quantity) and a.dim == b.dim):
            raise ValueError("needs two numbers of the same kind")
        return Quantity(min(a.value, b.value) if name == "min" else max(a.value, b.value), a.dim)

    return make


def _abs(a):
    if not isinstance(a, Quantity):
        raise ValueError("needs a number")
    return Quantity(abs(a.value), a.dim)


def _sqrt(a):
    if not isinstance(a, Quantity) or a.value < 0 or a.dim.root() is None:
        raise ValueError("needs a non-negative number whose unit is a square")
    return Quantity(math.sqrt(a.value), a.dim.root())


def _inverse(frame: Pose) -> Frame:
    return Frame(frame.inverse())


# name -> (arity, argument kinds, constructor)
BUILTINS = {
    "trans": (3, (U.LENGTH, U.LENGTH, U.LENGTH), _trans),
    "rotx": (1, (U.ANGLE,), lambda a: _matrix_pose(rotx(a))),
    "roty": (1, (U.ANGLE,), lambda a: _matrix_pose(roty(a))),
    "rotz": (1, (U.ANGLE,), lambda a: _matrix_pose(rotz(a))),
    "rpy": (3, (U.ANGLE, U.ANGLE, U.ANGLE), _rpy),
    "rot": (2, ("vector", U.ANGLE), _axis_angle),
    "quat": (4, (U.NONE, U.NONE, U.NONE, U.NONE), _quat),
    "joints": (6, (U.ANGLE,) * 6, lambda *q: Joints(tuple(q))),
    "inverse": (1, ("frame",), _inverse),
    "min": (2, ("any", "any"), _same_dim("min")),
    "max": (2, ("any", "any"), _same_dim("max")),
    "abs": (1, ("any",), _abs),
    "sqrt": (1, ("any",), _sqrt),
}

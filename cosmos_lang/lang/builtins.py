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


def _same_dims(name: str, dims) -> U.Dim:
    if len(set(dims)) > 1:
        raise ValueError(f"needs {len(dims)} values of the same kind, got {' and '.join(U.name_of(d) for d in dims)}")
    return dims[0]


def _root_dim(name: str, dims) -> U.Dim:
    root = dims[0].root()
    if root is None:
        raise ValueError(f"needs a value whose unit is a square, got {U.name_of(dims[0])}")
    return root


def _angle_dim(name: str, dims) -> U.Dim:
    if dims[0] != U.ANGLE:
        hint = " (write the unit: 30 deg)" if dims[0] == U.NONE else ""
        raise ValueError(f"needs an angle, got {U.name_of(dims[0])}{hint}")
    return U.NONE


def _atan2_dim(name: str, dims) -> U.Dim:
    _same_dims(name, dims)
    return U.ANGLE


def _checked_sqrt(x: float) -> float:
    if x < 0:
        raise ValueError("needs a value that is not negative")
    return math.sqrt(x)


# Functions on numbers, with their unit rules: name -> (arity, dims -> result dim, SI function).
# They take fixed quantities and measured or run-time values alike (the runtime evaluates them
# with the same functions: runtime/conditions.py).
NUMERIC = {
    "abs": (1, _same_dims, abs),
    "min": (2, _same_dims, min),
    "max": (2, _same_dims, max),
    "sqrt": (1, _root_dim, _checked_sqrt),
    "sin": (1, _angle_dim, math.sin),
    "cos": (1, _angle_dim, math.cos),
    "tan": (1, _angle_dim, math.tan),
    "atan2": (2, _atan2_dim, math.atan2),  # atan2(y, x): the angle of the point (x, y)
}


def result_dim(name: str, dims) -> U.Dim:
    """The unit of `name` applied to values of `dims`; ValueError with the reason if they do not fit."""
    return NUMERIC[name][1](name, tuple(dims))


def _numeric(name: str):
    def make(*args):
        if not all(isinstance(a, Quantity) for a in args):
            raise ValueError("needs numbers" if len(args) > 1 else "needs a number")
        dim = result_dim(name, [a.dim for a in args])
        return Quantity(float(NUMERIC[name][2](*(a.value for a in args))), dim)

    return make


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
    "joints": (6, (U.ANGLE,) * 6, lambda *q: Joints(tuple(q))),  # arity: the arm's joints (Checker.joint_count)
    "inverse": (1, ("frame",), _inverse),
    **{name: (arity, ("any",) * arity, _numeric(name)) for name, (arity, _, _) in NUMERIC.items()},
}

"""From the DH chain to a kinematic tree: where each body, joint and frame sits.

The body of link i is its joint frame turned by q_i about its z axis. In the
standard convention (the PUMA's) the joint frame is DH frame {i-1} and frame
{i} is X_i = Tz(d_i) Tx(a_i) Rx(alpha_i) further on; in the modified one
(Craig's, Franka's) the joint frame is Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i)
from frame {i-1} and frame {i} is the body itself (`Link.X_body_frame`,
`Link.X_previous_frame_joint`). Data given in frame {i} (centre of mass,
inertia, collision shapes) is placed in the body through X_body_frame. Both
model builders (MuJoCo and pinocchio) use these functions, and nothing else,
to place things.
"""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.params import ArmParams, Link


def joint_placements(params: ArmParams) -> list[np.ndarray]:
    """(4, 4) pose of joint frame i in its parent body (the world for joint 1)."""
    frames_before = [np.eye(4)] + [link.X_body_frame for link in params.links[:-1]]  # frame {i-1} in body i-1
    return [T_body_previous @ link.X_previous_frame_joint for T_body_previous, link in zip(frames_before, params.links)]


def inertial_in_body(link: Link) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], COM (3,) [m] and inertia about the COM (3, 3) [kg m^2] in the link's body frame."""
    X = link.X_body_frame
    R = X[:3, :3]
    com_body = R @ np.asarray(link.com_m) + X[:3, 3]
    inertia_body = R @ link.inertia_matrix_kgm2 @ R.T
    return link.mass_kg, com_body, inertia_body


def distal_in_body(link: Link, T_distal_x: Pose | np.ndarray) -> np.ndarray:
    """(4, 4) something given in DH frame {i} (a shape, a site), placed in link i's body."""
    T = T_distal_x.matrix() if isinstance(T_distal_x, Pose) else np.asarray(T_distal_x)
    return link.X_body_frame @ T


def T_last_body_flange(params: ArmParams) -> np.ndarray:
    """(4, 4) the flange in the last link's body frame: frame {n} there, then T_6_flange (T_n_flange)."""
    return params.links[-1].X_body_frame @ params.T_6_flange.matrix()

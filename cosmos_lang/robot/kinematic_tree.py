"""From the DH chain to a kinematic tree: where each body, joint and frame sits.

The body of link i sits at joint frame {i-1}, turned by q_i about its z axis;
DH frame {i} is X_i = Tz(d_i) Tx(a_i) Rx(alpha_i) further on. Data given in
frame {i} (centre of mass, inertia, collision shapes) is therefore placed in
the body through X_i. Both model builders (MuJoCo and pinocchio) use these
functions, and nothing else, to place things.
"""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.params import ArmParams, Link


def joint_placements(params: ArmParams) -> list[np.ndarray]:
    """(4, 4) pose of joint frame i in its parent body: identity, X_1, ..., X_{n-1}."""
    return [np.eye(4)] + [link.X_distal for link in params.links[:-1]]


def inertial_in_body(link: Link) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], COM (3,) [m] and inertia about the COM (3, 3) [kg m^2] in the link's body frame."""
    X = link.X_distal
    R = X[:3, :3]
    com_body = R @ np.asarray(link.com_m) + X[:3, 3]
    inertia_body = R @ np.diag(link.inertia_kgm2) @ R.T
    return link.mass_kg, com_body, inertia_body


def distal_in_body(link: Link, T_distal_x: Pose | np.ndarray) -> np.ndarray:
    """(4, 4) something given in DH frame {i} (a shape, a site), placed in link i's body."""
    T = T_distal_x.matrix() if isinstance(T_distal_x, Pose) else np.asarray(T_distal_x)
    return link.X_distal @ T


def T_last_body_flange(params: ArmParams) -> np.ndarray:
    """(4, 4) the flange in the last link's body frame: X_n T_6_flange."""
    return params.links[-1].X_distal @ params.T_6_flange.matrix()

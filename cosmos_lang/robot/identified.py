"""The arm's friction and weight as measured on the arm: fits, and the model they give.

A parameter file gives the drawing's friction and masses; a real arm differs (docs/plant.md).
`runtime/identification.py` moves the arm and measures the torques its joints need; this module
turns those measurements into numbers and the numbers into an `ArmParams` for the controller.

- Friction: a joint passed at a constant rate v both ways needs tau(+v) = g + Tc + b v and
  tau(-v) = g - Tc - b v at the same angles, so half their difference is Tc + b |v|, whatever
  the weight; two rates give Tc and b (Armstrong-Helouvry, "Control of Machines with Friction",
  Kluwer 1991, sec. 3.2: constant-velocity friction identification).
- Weight: the mean of the two is the gravity torque g(q), linear in each body's mass and first
  moment, g = Y(q) pi (pinocchio's joint-torque regressor at rest; Atkeson, An and Hollerbach,
  "Estimation of Inertial Parameters of Manipulator Loads and Links", IJRR 1986). Not every
  combination of pi shows in g, so the fit is the most probable change from the drawing under a
  Gaussian prior (a ridge regression): only what the measurements show moves.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from cosmos_lang.robot.kinematic_tree import inertial_in_body
from cosmos_lang.robot.params import ArmParams, Link

GRAVITY_PARAMETERS = 4  # per body: mass and first moment (m, m cx, m cy, m cz); the rest do not act at rest
PRIOR_MASS_FRACTION = 0.2  # the drawing's masses are trusted to about this fraction (1 sigma)
PRIOR_COM_M = 0.02  # ... and its centres of mass to about this [m] (1 sigma)
PRIOR_PAYLOAD_KG = 0.5  # the last body may carry an unmodelled load of about this (1 sigma)
TORQUE_NOISE_NM = 0.05  # the measured gravity torques are this good (1 sigma) [N m]


@dataclass(frozen=True)
class JointFriction:
    """Coulomb and viscous friction per joint, at the joint."""

    coulomb_Nm: tuple[float, ...]
    viscous_Nms: tuple[float, ...]


def fit_friction(rates_rad_s: np.ndarray, half_differences_Nm: np.ndarray, smoothing_rad_s=None) -> JointFriction:
    """Tc and b per joint from passes at several rates: (k, n) |v| and (k, n) half of tau(+v) - tau(-v).

    A least-squares fit of Tc + b |v| per joint, both kept >= 0; a joint with a smooth friction model
    (`smoothing_rad_s[j]`, Link.coulomb_smoothing_rad_s; None: dry) is fitted as Tc tanh(|v| / v_s) + b |v|.
    """
    v, h = np.abs(np.asarray(rates_rad_s, float)), np.asarray(half_differences_Nm, float)
    smoothing = [None] * v.shape[1] if smoothing_rad_s is None else list(smoothing_rad_s)
    coulomb, viscous = [], []
    for j in range(v.shape[1]):
        shape = np.ones(len(v)) if smoothing[j] is None else np.tanh(v[:, j] / smoothing[j])
        A = np.column_stack([shape, v[:, j]])
        (tc, b), *_ = np.linalg.lstsq(A, h[:, j], rcond=None)
        if b < 0.0:  # no viscous friction shows: all of it is Coulomb's
            tc, b = float(np.mean(h[:, j] / shape)), 0.0
        coulomb.append(max(0.0, float(tc)))
        viscous.append(float(b))
    return JointFriction(tuple(coulomb), tuple(viscous))


def gravity_regressor(model: pin.Model, data: pin.Data, q_rad: np.ndarray) -> np.ndarray:
    """(n, 4 n) Y with g(q) = Y(q) pi, pi = each body's (m, m c) in its joint frame [kg, kg m]."""
    n = model.nv
    Y = pin.computeJointTorqueRegressor(model, data, np.asarray(q_rad, float), np.zeros(n), np.zeros(n))
    columns = [10 * i + k for i in range(n) for k in range(GRAVITY_PARAMETERS)]
    return np.array(Y[:, columns])


def gravity_parameters(model: pin.Model) -> np.ndarray:
    """(4 n,) pi of the model's bodies (m, m c), joint frames."""
    return np.concatenate([np.asarray(model.inertias[i + 1].toDynamicParameters())[:GRAVITY_PARAMETERS] for i in range(model.nv)])


def fit_gravity(model: pin.Model, regressors: np.ndarray, torques_Nm: np.ndarray) -> np.ndarray:
    """(n, 4) the change of each body's (m, m c) that best explains measured gravity torques.

    `regressors` (k, n, 4 n): Y at each measurement; `torques_Nm` (k, n): the measured g. The most
    probable change under the prior above (masses to PRIOR_MASS_FRACTION, centres of mass to
    PRIOR_COM_M, the last body a payload of PRIOR_PAYLOAD_KG), with TORQUE_NOISE_NM on each torque.
    """
    n = model.nv
    pi = gravity_parameters(model)
    Y = np.asarray(regressors, float).reshape(-1, GRAVITY_PARAMETERS * n)
    residual = np.asarray(torques_Nm, float).reshape(-1) - Y @ pi
    sigma = np.empty(GRAVITY_PARAMETERS * n)
    for i in range(n):
        m = pi[GRAVITY_PARAMETERS * i]
        sigma_m = PRIOR_MASS_FRACTION * m + (PRIOR_PAYLOAD_KG if i == n - 1 else 0.0)
        # the first moment moves with the mass at the centre of mass and with the centre itself
        lever = np.abs(pi[GRAVITY_PARAMETERS * i + 1 : GRAVITY_PARAMETERS * (i + 1)]) / max(m, 1e-9)
        sigma[GRAVITY_PARAMETERS * i] = sigma_m
        sigma[GRAVITY_PARAMETERS * i + 1 : GRAVITY_PARAMETERS * (i + 1)] = np.hypot(sigma_m * lever, (m + sigma_m) * PRIOR_COM_M)
    # MAP: min |Y d - r|^2 / s_tau^2 + |d / sigma|^2, solved in the scaled variable d = sigma u
    A = np.vstack([Y * sigma / TORQUE_NOISE_NM, np.eye(len(sigma))])
    b = np.concatenate([residual / TORQUE_NOISE_NM, np.zeros(len(sigma))])
    u, *_ = np.linalg.lstsq(A, b, rcond=None)
    return (sigma * u).reshape(n, GRAVITY_PARAMETERS)


def identified_params(params: ArmParams, friction: JointFriction | None, gravity_change: np.ndarray | None) -> ArmParams:
    """`params` with measured friction (at the motors: Tc / |G|, b / G^2) and each link's (m, m c) changed.

    A change on the last body (which also carries the tool) goes to the last link: the tool stays
    as its definition says, what it carries unmodelled is counted in the link.
    """
    links = list(params.links)
    for i, link in enumerate(links):
        changes = {}
        if friction is not None:
            G = link.gear_ratio
            tc_pos, tc_neg = link.coulomb_motor_Nm
            scale = friction.coulomb_Nm[i] / link.coulomb_Nm if link.coulomb_Nm > 0 else 0.0
            changes.update(viscous_motor_Nms=friction.viscous_Nms[i] / G**2, coulomb_motor_Nm=(tc_pos * scale, tc_neg * scale))
        if gravity_change is not None:
            changes.update(_moved_mass(link, gravity_change[i]))
        links[i] = replace(link, **changes)
    return replace(params, links=tuple(links))


def _moved_mass(link: Link, change: np.ndarray) -> dict:
    """The link's mass and centre of mass (DH frame {i}) after a change of its body's (m, m c)."""
    mass, com_body, _ = inertial_in_body(link)
    new_mass = max(0.1 * mass, mass + float(change[0]))
    new_com_body = (mass * com_body + np.asarray(change[1:4])) / new_mass
    X = link.X_body_frame
    com_dh = X[:3, :3].T @ (new_com_body - X[:3, 3])
    return {"mass_kg": new_mass, "com_m": tuple(float(c) for c in com_dh)}

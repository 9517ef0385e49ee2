"""An extended-state observer of the torque the controller's model does not account for.

The observer runs the arm's model beside the arm, per joint with the states (q, qd, d):

    dq^/dt  = qd^ + l1 e
    dqd^/dt = FD(q, qd^, tau - f + J_flange^T F_tool) + d^ + l2 e        e = q - q^ (the encoders)
    dd^/dt  = l3 e

FD is the model's forward dynamics (pinocchio's ABA), f the friction the command compensates by
the model, and d (an acceleration) everything the model misses: its errors (masses, centres of
mass, friction, a tilted mount) and whatever else pushes the arm. Its model is the arm *without its
tool*: everything beyond the wrist sensor (the tool's weight and inertia, a payload, the contact)
reaches the arm as the wrench the sensor measures, J_flange^T F_tool->flange, an input. The gains
put the three poles at -w (l1 = 3 w, l2 = 3 w^2, l3 = w^3; Gao, "Scaling and bandwidth-
parameterization based controller tuning", ACC 2003; Han, "From PID to active disturbance rejection
control", IEEE Trans. Industrial Electronics 2009). The encoder angles are never differentiated,
so their counts do not become rate noise.

A joint at rest is held by its stiction, which takes up whatever the command gives it, up to its
Coulomb friction: the model cannot tell there what the arm would do, and an observer that kept
learning would read the command itself as a disturbance (measured: program 01 then ends 11.8 mm
from `qn` on a plant with +-10 % masses and +-30 % friction). So the model sticks too: a joint
whose estimated rate is within `rest_band_rad_s` and whose torque at rest (A_jj times its
frictionless acceleration, the compensation included) is within the model's Coulomb friction is
predicted not to accelerate, and its d^ holds. And d^ learns only where the friction the command
compensated is the arm's: where the command's Coulomb term (turned along the motion it expects,
control/osc.py) is within 10 % of the model's full Coulomb friction against the motion the joint
has (sliding) or is about to have (breaking away). Elsewhere (the term slewing through a reversal,
a joint creeping or chattering in stick-slip) the two disagree by up to twice the Coulomb friction,
and an observer learning there reads the difference as a model error. Measured: learning on every
joint not stuck, programs 04 and 08 miss their force `expect`s on the realistic plant (seed 1),
and on the ideal plant a slow search's joint 2 learnt -21 N m in 0.2 s and jammed program 07's peg;
holding on every joint in the rest band instead, 07 still jams on the ideal plant (its joint 2
learnt -3.2 N m while chattering above the band). A model error larger than the
stiction moves the joint, and is learnt then; with the friction compensation off (no Coulomb
friction in the model) every joint always learns.

Adding -A(q) d^ to the command makes the arm behave as the model the operational-space law was
written for: the step responses stay those of the unit mass, a heavier link does not sag. Bounded
at a fraction of each torque limit. (The sensor's reading is used as zeroed by the tare; a weight
read at the tare and not in the tool's model, an unmodelled payload, is then the arm's error and is
cancelled too.)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from cosmos_lang.robot.pinocchio_model import build_pinocchio_model
from cosmos_lang.robot.arm import Arm


CONSISTENT_FRACTION = 0.1  # the command's Coulomb term within 10 % of the model's, along the motion: d^ learns


class DisturbanceObserver:
    """d^, the arm's unmodelled acceleration [rad/s^2], and the torque that cancels it, one servo tick at a time."""

    def __init__(self, arm: Arm, bandwidth_rad_s: float, period_s: float, limit_fraction: float = 0.3,
                 coulomb_Nm=None, rest_band_rad_s: float = 0.01):
        if not (bandwidth_rad_s > 0 and period_s > 0 and 0 < limit_fraction <= 1):
            raise ValueError("the observer needs a bandwidth > 0 rad/s, a period > 0 s and a limit fraction in (0, 1]")
        if bandwidth_rad_s * period_s > 0.5:
            raise ValueError(f"an observer bandwidth of {bandwidth_rad_s:g} rad/s is too high for a {period_s * 1e3:g} ms period (w dt <= 0.5)")
        self.model, frames = build_pinocchio_model(arm.params, arm.params.tool("none"))  # the arm up to the sensor
        self.data = self.model.createData()
        self.flange_frame = frames.flange
        w = bandwidth_rad_s
        self.l1, self.l2, self.l3 = 3.0 * w, 3.0 * w * w, w**3
        self.period_s = period_s
        self.rest_band_rad_s = rest_band_rad_s
        self.coulomb_Nm = np.zeros(arm.dof) if coulomb_Nm is None else np.asarray(coulomb_Nm, dtype=float)  # the model's
        self._stuck = np.zeros(arm.dof, dtype=bool)
        self._holding = np.zeros(arm.dof, dtype=bool)  # joints whose d^ holds this tick (the friction input is not trusted)
        self._M_at: tuple[np.ndarray | None, np.ndarray | None] = (None, None)  # (q, A(q)) of the last compensation
        self.limit_Nm = limit_fraction * np.asarray(arm.torque_limit)
        n = arm.dof
        self.q: np.ndarray | None = None  # q^
        self.qd = np.zeros(n)  # qd^
        self.d = np.zeros(n)  # d^ [rad/s^2]
        self._accel = np.zeros(n)  # FD of the last tick's input

    def update(self, q_rad: np.ndarray) -> None:
        """Advance the estimate over the last period with the last tick's input, and correct it by this tick's angles."""
        q = np.asarray(q_rad, dtype=float)
        if self.q is None:
            self.q = q.copy()
            return
        dt = self.period_s
        e = q - self.q
        self.q = self.q + dt * (self.qd + self.l1 * e)
        self.qd = self.qd + dt * (self._accel + self.d + self.l2 * e)
        self.d = np.where(self._holding, self.d, self.d + dt * self.l3 * e)

    def compensation(self, q_rad: np.ndarray, null_space: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """-A(q) d^, bounded: the torque that cancels what the arm's model misses [N m].

        With `null_space` = (N^T A, A^-1) of the controller's task (the parameter level's), only the part
        the task feels: -(tau - N^T tau) = -J^T Jbar^T tau, tau = A d^ (Khatib 1987, section 7). What
        acts in the null space (an elbow pushed) is left to its own stiffness: the arm yields there, the
        tool does not.
        """
        q = np.asarray(q_rad, dtype=float)
        M = pin.crba(self.model, self.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        self._M_at = (q.copy(), M)  # `sent` at the same angles needs its diagonal
        cancelled = M @ self.d
        if null_space is not None:
            NT_A, A_inv = null_space
            cancelled = cancelled - NT_A @ (A_inv @ cancelled)
        return -np.clip(cancelled, -self.limit_Nm, self.limit_Nm)

    def sent(self, q_rad: np.ndarray, tau_Nm: np.ndarray, friction_Nm: np.ndarray, wrench_sensor: np.ndarray,
             coulomb_in_effect_Nm: np.ndarray | None = None) -> None:
        """This tick's input: the torque sent, the friction the command compensated by the model in it (and, of
        that, its Coulomb term), and the wrist sensor's reading less its zeroed bias (the flange's wrench on the
        tool, sensor frame, about its origin)."""
        model, data = self.model, self.data
        q = np.asarray(q_rad, dtype=float)
        J = pin.computeFrameJacobian(model, data, q, self.flange_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = data.oMf[self.flange_frame].rotation  # placed by the Jacobian's forward kinematics
        tool_on_flange = -np.concatenate([R @ wrench_sensor[:3], R @ wrench_sensor[3:]])
        tau = np.asarray(tau_Nm) - np.asarray(friction_Nm) + J.T @ tool_on_flange
        self._accel = pin.aba(model, data, q, self.qd, tau).copy()
        slow = np.abs(self.qd) < self.rest_band_rad_s
        Tc = self.coulomb_Nm
        self._stuck = np.zeros_like(slow)
        push = np.zeros_like(Tc)
        if np.any(slow & (Tc > 0)):
            # at rest nothing cancels friction: the whole torque sent meets the stiction
            at_rest = pin.aba(model, data, q, np.zeros_like(q), np.asarray(tau_Nm) + J.T @ tool_on_flange)
            q_M, M = self._M_at
            M_diag = np.diag(M) if q_M is not None and np.array_equal(q_M, q) else np.diag(pin.crba(model, data, q))
            push = M_diag * at_rest
            self._stuck = slow & (np.abs(push) <= Tc)
        if coulomb_in_effect_Nm is None:  # no word of the command's Coulomb term: trust it only while sliding
            self._holding = slow & (Tc > 0)
        else:
            # the friction the command compensated is the arm's only where its Coulomb term is the model's full
            # friction against the motion the joint has (sliding) or is about to have (breaking away)
            direction = np.where(slow, np.sign(push), np.sign(self.qd))
            consistent = np.abs(np.asarray(coulomb_in_effect_Nm) - Tc * direction) <= CONSISTENT_FRACTION * Tc
            self._holding = (Tc > 0) & (self._stuck | ~consistent)
        self._accel = np.where(self._stuck, 0.0, self._accel)

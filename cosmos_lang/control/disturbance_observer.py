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

f is the model's friction at the observer's own rate estimate, not the command's compensation:
the command turns its Coulomb term along the motion it expects (control/osc.py), the arm's friction
opposes the motion it has, and an observer told the former reads every difference between the two as
a disturbance (measured on the ideal plant: a slow search's joint 2 learnt -21 N m within 0.2 s and
jammed program 07's peg). The model is Karnopp's stick-slip friction (Karnopp, "Computer simulation
of stick-slip friction in mechanical dynamic systems", ASME J. Dyn. Syst. Meas. Control 1985): a
joint moving faster than `rest_band_rad_s` meets b qd^ + Tc sign(qd^); a slower one whose torque at
rest (A_jj times its frictionless acceleration) is within Tc sticks, is predicted not to accelerate,
and its d^ holds, for the model cannot tell there what the arm would do (an observer that kept
learning at rest read the command itself as a disturbance: program 01 then ended 11.8 mm from `qn`
on a plant with +-10 % masses and +-30 % friction); a slower one pushed harder breaks away, meeting
Tc against the push. A model error larger than the stiction moves the joint, and is learnt then;
with the friction compensation off (no friction in the model) every joint always learns.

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
from cosmos_lang.robot.puma560 import Puma560


class DisturbanceObserver:
    """d^, the arm's unmodelled acceleration [rad/s^2], and the torque that cancels it, one servo tick at a time."""

    def __init__(self, arm: Puma560, bandwidth_rad_s: float, period_s: float, limit_fraction: float = 0.3,
                 coulomb_Nm=None, viscous_Nms=None, rest_band_rad_s: float = 0.01):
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
        self.viscous_Nms = np.zeros(arm.dof) if viscous_Nms is None else np.asarray(viscous_Nms, dtype=float)  # [N m s/rad]
        self._stuck = np.zeros(arm.dof, dtype=bool)
        self._slow = np.zeros(arm.dof, dtype=bool)  # joints whose d^ holds (within the rest band, with friction)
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
        self.d = np.where(self._slow, self.d, self.d + dt * self.l3 * e)  # a slow joint's d^ holds

    def compensation(self, q_rad: np.ndarray) -> np.ndarray:
        """-A(q) d^, bounded: the torque that cancels what the arm's model misses [N m]."""
        q = np.asarray(q_rad, dtype=float)
        M = pin.crba(self.model, self.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        self._M_at = (q.copy(), M)  # `sent` at the same angles needs its diagonal
        return -np.clip(M @ self.d, -self.limit_Nm, self.limit_Nm)

    def sent(self, q_rad: np.ndarray, tau_Nm: np.ndarray, wrench_sensor: np.ndarray) -> None:
        """This tick's input: the torque sent and the wrist sensor's reading less its zeroed bias
        (the flange's wrench on the tool, sensor frame, about its origin)."""
        model, data = self.model, self.data
        q = np.asarray(q_rad, dtype=float)
        J = pin.computeFrameJacobian(model, data, q, self.flange_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = data.oMf[self.flange_frame].rotation  # placed by the Jacobian's forward kinematics
        tool_on_flange = -np.concatenate([R @ wrench_sensor[:3], R @ wrench_sensor[3:]])
        tau = np.asarray(tau_Nm, dtype=float) + J.T @ tool_on_flange  # without friction
        Tc, qd = self.coulomb_Nm, self.qd
        friction = self.viscous_Nms * qd + Tc * np.sign(qd)  # Karnopp: sliding
        slow = np.abs(qd) < self.rest_band_rad_s
        self._stuck = np.zeros_like(slow)
        self._slow = slow & (Tc > 0)
        if np.any(self._slow):
            q_M, M = self._M_at
            M_diag = np.diag(M) if q_M is not None and np.array_equal(q_M, q) else np.diag(pin.crba(model, data, q))
            push = M_diag * pin.aba(model, data, q, np.zeros_like(q), tau)  # [N m] the torque each joint meets at rest
            self._stuck = slow & (np.abs(push) <= Tc)
            friction = np.where(slow, np.where(self._stuck, 0.0, Tc * np.sign(push)), friction)  # breaking away
        self._accel = np.where(self._stuck, 0.0, pin.aba(model, data, q, qd, tau - friction))

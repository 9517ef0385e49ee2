"""What the controller is asked to do besides the setpoint: task space, gains, rates, limits.

Gains are those of the decoupled end effector, a unit mass per axis
(Khatib 1987, eq. 11): kp in 1/s^2, kv in 1/s, so kp = wn^2 and
kv = 2 zeta wn whatever the arm's configuration.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np


class TaskSpace(str, Enum):
    """The operational coordinates the end effector is controlled in."""

    POSE = "pose"  # position and orientation: 6 coordinates
    POSITION = "position"  # position only: 3 coordinates, the arm is redundant (section 7)
    POSITION_AXIS = "position_axis"  # position and the tool axis direction: 5 coordinates

    @property
    def dim(self) -> int:
        return {"pose": 6, "position": 3, "position_axis": 5}[self.value]


def _six(name: str, values) -> tuple[float, ...]:
    array = np.broadcast_to(np.asarray(values, dtype=float), (6,))
    if not np.all(np.isfinite(array)) or np.any(array < 0):
        raise ValueError(f"{name} must be 6 finite non-negative numbers, got {values!r}")
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class TaskGains:
    """Per-axis gains [x y z rx ry rz] of the unit-mass end effector, world axes."""

    kp_1_s2: tuple[float, ...] = (100.0,) * 6  # stiffness per unit mass [1/s^2]
    kv_1_s: tuple[float, ...] = (20.0,) * 6  # damping per unit mass [1/s]

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp_1_s2", _six("kp", self.kp_1_s2))
        object.__setattr__(self, "kv_1_s", _six("kv", self.kv_1_s))

    @classmethod
    def from_bandwidth(cls, wn_rad_s: float, zeta: float = 1.0, wn_rot_rad_s: float | None = None) -> TaskGains:
        """kp = wn^2, kv = 2 zeta wn (critically damped for zeta = 1)."""
        wr = wn_rad_s if wn_rot_rad_s is None else wn_rot_rad_s
        wn = np.array([wn_rad_s] * 3 + [wr] * 3)
        return cls(tuple(wn**2), tuple(2.0 * zeta * wn))


@dataclass(frozen=True)
class NullSpaceGains:
    """What the redundant freedom does (Khatib 1987, section 7): damp joint motion, pull to a posture."""

    kv_1_s: float = 10.0  # joint-velocity damping per unit joint inertia [1/s]
    kp_1_s2: float = 0.0  # posture stiffness per unit joint inertia [1/s^2]; 0 = no posture
    q_posture_rad: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.kv_1_s < 0 or self.kp_1_s2 < 0:
            raise ValueError("null-space gains must be >= 0")
        if self.kp_1_s2 > 0 and self.q_posture_rad is None:
            raise ValueError("a posture stiffness needs a posture (q_posture_rad)")


@dataclass(frozen=True)
class ControllerConfig:
    """Everything the operational-space controller needs besides the arm model and the setpoint."""

    task: TaskSpace = TaskSpace.POSE
    gains: TaskGains = field(default_factory=TaskGains)
    null_space: NullSpaceGains = field(default_factory=NullSpaceGains)
    servo_rate_hz: float = 1000.0
    parameter_rate_hz: float = 250.0
    friction_compensation: bool = True
    coulomb_smoothing_rad_s: float = 0.003  # v_s: tanh(u / v_s) replaces sign(u)
    coulomb_horizon_s: float = 0.05  # h: Coulomb friction is compensated along u = qd + h qdd*
    # Optional smoothing of the Coulomb term: it changes per tick by at most this fraction of the
    # joint's torque limit per second (or as much as the rest of the command changed). A joint rate
    # crossing zero flips the term by 2 Tc (over half the limit at the shoulder), a torque step of
    # 10-35 % of a limit in one tick. Off by default: slewed, the plant's own friction, which flips
    # at once, is uncompensated meanwhile, and the paper's step responses lose their decoupling
    # (measured in docs/controller.md, "Friction compensation and torque steps").
    coulomb_slew_1_s: float | None = None  # [1/s]; None: not limited
    # Singularity treatment (section 8): directions of J A^-1 J^T whose eigenvalue (an inverse
    # effective mass, rotations scaled by length_scale_m^2) falls below singular_high are
    # blended out, fully at singular_low.
    singular_low_1_kg: float = 0.0005
    singular_high_1_kg: float = 0.002
    length_scale_m: float = 0.3
    # On a plant without tachometers (docs/plant.md) the joint rates are estimated from the
    # encoder angles: a backward difference through a first-order low-pass at this cutoff.
    joint_rate_filter_hz: float = 100.0
    # The force axes' velocity limits watch the velocity through a first-order low-pass at this
    # cutoff (None: as it is). With rates from encoders a count is a step of the rate estimate
    # (25-30 mm/s at the tool for one count of the shoulder), which the limit's strong damping
    # would brake as if it were motion; 10 Hz keeps a count's step under a slow limit.
    velocity_limit_filter_hz: float | None = None
    # An extended-state observer of the torque the model misses (control/disturbance_observer.py):
    # its bandwidth [rad/s] (None: off), and its bound as a fraction of each joint's torque limit.
    disturbance_observer_rad_s: float | None = None
    disturbance_limit_fraction: float = 0.3
    # On an arm with joints to spare the observer cancels only what the task feels (J^T Jbar^T of the
    # estimate): a push on the elbow moves it in the null space, against the posture, and not the
    # tool. None = on for arms of more than 6 joints, True or False.
    disturbance_task_only: bool | None = None
    # The model the controller runs on: the parameter file (False) or, before the task, the arm's
    # friction and weight measured on the arm itself (runtime/identification.py, docs/plant.md).
    identify_model: bool = False
    joint_velocity_limit_rad_s: float = 3.0  # above this, extra damping pulls the joint rate back
    # With the wrist sensor, external wrenches on position axes are made to act on each axis alone
    # (a push along x does not move z through the arm's inertia coupling); see docs/controller.md.
    external_force_decoupling: bool = True
    # Joint limits repel like obstacles (eq. 47 in joint space): within the zone of a limit, with a
    # fraction of the actuator limit at a fifth of the zone.
    joint_limit_avoidance: bool = True
    joint_limit_zone_rad: float = 0.15
    joint_limit_torque_fraction: float = 0.5
    # On an arm with joints to spare for its task the limits also repel in the null space (Khatib
    # 1987, section 7; eq. 47's potential as a joint acceleration there), from further out, so that
    # self-motion keeps the joints away before the full-space potential above would push the tool:
    # None = on for arms of more than 6 joints (the PUMA's figures are the paper's), True or False.
    null_space_joint_limits: bool | None = None
    null_space_limit_zone_rad: float = 0.35  # [rad] rho0 of the null-space potential
    null_space_limit_accel_rad_s2: float = 200.0  # [rad/s^2] its pull at a fifth of the zone
    # On such an arm an obstacle's repulsion of the links before the wrist (the elbow, the forearm)
    # acts in the task's null space, N^T J_p^T F_p: the arm's self-motion takes the link away and
    # the tool keeps to its path; the wrist (the last two links) and the tool are repelled as the
    # paper has it, through the task (section 10): routed through the null space, a wrist under an
    # obstacle could not lower the tool and touched it (183 ticks, the composite of validation/
    # avoidance.py on the Panda; none through the task). None = on beyond 6 joints, True or False.
    null_space_link_avoidance: bool | None = None
    # A force axis out of contact pulls the position axes along through Lambda^-1; the term that
    # cancels it comes in once the force axes have sensed nothing for this long [s] (a tool resting
    # on a surface senses nothing either, docs/controller.md). None = 0.1 s on an arm of up to 6
    # joints (the PUMA), 0.02 s on one of more (the Panda's light links couple more).
    force_free_after_s: float | None = None
    joint_velocity_damping_1_s: float = 50.0
    # Round an obstacle rather than stop in front of it: where the tool's link is repelled and its goal lies behind
    # the obstacle, a force tangent to the obstacle (this fraction of the repulsion) turns it round
    # (control/avoidance.py, circulation_torque). None = on beyond 6 joints (the PUMA keeps the paper's FIRAS).
    obstacle_circulation: bool | None = None
    obstacle_circulation_gain: float = 1.0

    def __post_init__(self) -> None:
        if not (self.servo_rate_hz > 0 and self.parameter_rate_hz > 0):
            raise ValueError("servo and parameter rates must be > 0")
        if self.parameter_rate_hz > self.servo_rate_hz:
            raise ValueError("the parameter-evaluation rate cannot exceed the servo rate")
        if self.velocity_limit_filter_hz is not None and not self.velocity_limit_filter_hz > 0:
            raise ValueError("the velocity limits' filter needs a cutoff > 0 Hz (None: unfiltered)")
        if self.force_free_after_s is not None and not self.force_free_after_s > 0:
            raise ValueError("force_free_after_s must be > 0 s (None: the arm's default)")
        if not self.obstacle_circulation_gain >= 0:
            raise ValueError("the obstacle circulation's gain must be >= 0 (a fraction of the repulsion)")
        if self.coulomb_slew_1_s is not None and not self.coulomb_slew_1_s > 0:
            raise ValueError("the Coulomb term's slew must be > 0 (None: not limited)")
        if not 0 < self.singular_low_1_kg < self.singular_high_1_kg:
            raise ValueError("need 0 < singular_low < singular_high")
        object.__setattr__(self, "task", TaskSpace(self.task))

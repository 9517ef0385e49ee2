"""Do the plant (MuJoCo) and the controller's model (pinocchio) describe the same arm?

A model-based controller cancels the arm's dynamics with its model; where the two disagree the
cancellation leaves a residue no gain can see. The built-in arms are built from one parameter file
by two builders; an arm described in a URDF or MJCF file is read by two different parsers, which
have disagreed before (pinocchio's MJCF parser dropped a jointless root body's placement,
stack-of-tasks/pinocchio#2782). So before an arm runs, `parity` compares the two at random
configurations within the joint limits and brisk rates: the tool point's pose, the tool Jacobian,
the mass matrix and the bias torque (Coriolis, centrifugal, gravity), and `require_parity` refuses
an arm whose models differ beyond `ParityTolerance`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.scene import Scene
from cosmos_lang.robot.arm import Arm

SAMPLES = 20  # random configurations per check
RATE_RAD_S = 2.0  # |qd| up to this at each: brisk, so that the velocity terms show


@dataclass(frozen=True)
class ParityTolerance:
    """The largest disagreement accepted: absolute for the pose and the Jacobian, relative to the model's
    largest entry (at the same configuration) for the mass matrix and the bias torque."""

    position_m: float = 1e-6
    rotation_rad: float = 1e-6
    jacobian: float = 1e-6  # [m/rad, rad/rad]
    mass_matrix_relative: float = 1e-6
    bias_relative: float = 1e-6


@dataclass(frozen=True)
class Disagreement:
    """The largest difference of one quantity over the samples, and where it was."""

    quantity: str
    value: float  # in the quantity's unit (relative for the mass matrix and the bias)
    limit: float
    q_rad: tuple[float, ...]

    @property
    def ok(self) -> bool:
        return self.value <= self.limit


@dataclass(frozen=True)
class ParityReport:
    arm: str
    tool: str
    samples: int
    disagreements: tuple[Disagreement, ...]
    tolerance: ParityTolerance = field(default_factory=ParityTolerance)

    @property
    def ok(self) -> bool:
        return all(d.ok for d in self.disagreements)

    @property
    def worst(self) -> Disagreement:
        """The quantity furthest over (or nearest to) its limit."""
        return max(self.disagreements, key=lambda d: d.value / d.limit)

    def summary(self) -> str:
        """One line: "agree at 20 configurations (largest: mass matrix 3.1e-15 relative, ...)"."""
        figures = ", ".join(f"{d.quantity} {d.value:.1e}" for d in self.disagreements)
        verdict = "agree" if self.ok else "DISAGREE"
        return f"plant and model {verdict} at {self.samples} random configurations (largest differences: {figures})"


def _rotation_angle_rad(R: np.ndarray) -> float:
    """The angle of rotation R: atan2 of its sine and cosine parts (exact near 0, where arccos of the trace is not)."""
    sine = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(sine, (np.trace(R) - 1.0) / 2.0))


def parity(plant: Plant, arm: Arm, *, samples: int = SAMPLES, seed: int = 0,
           tolerance: ParityTolerance | None = None) -> ParityReport:
    """Compare `plant` and `arm` at `samples` random states (drawn from `seed`). Moves `plant`'s state:
    give it a plant of its own (`parity_of` does)."""
    tolerance = tolerance or ParityTolerance()
    if plant.dof != arm.dof:
        raise ModelError(f"the plant has {plant.dof} joints and the model {arm.dof}: not the same arm")
    rng = np.random.default_rng(seed)
    worst = {name: (0.0, ()) for name in ("tool position [m]", "tool rotation [rad]", "tool Jacobian",
                                         "mass matrix (relative)", "bias torque (relative)")}

    def note(name: str, value: float, q: np.ndarray) -> None:
        if value > worst[name][0] or not np.isfinite(value):
            worst[name] = (float(value), tuple(float(v) for v in q))

    for _ in range(samples):
        q = rng.uniform(arm.q_min, arm.q_max)
        qd = rng.uniform(-RATE_RAD_S, RATE_RAD_S, size=arm.dof)
        plant.set_state(q, qd)
        T_plant, T_model = plant.tool_pose(), arm.tool_pose(q)
        note("tool position [m]", float(np.linalg.norm(T_plant[:3, 3] - T_model[:3, 3])), q)
        note("tool rotation [rad]", _rotation_angle_rad(T_plant[:3, :3].T @ T_model[:3, :3]), q)
        note("tool Jacobian", float(np.abs(plant.site_jacobian("tool_point") - arm.tool_jacobian(q)).max()), q)
        M = arm.mass_matrix(q)
        note("mass matrix (relative)", float(np.abs(plant.mass_matrix() - M).max() / np.abs(M).max()), q)
        bias = arm.bias(q, qd)
        note("bias torque (relative)", float(np.abs(plant.bias_torque() - bias).max() / max(np.abs(bias).max(), 1e-9)), q)

    limits = (tolerance.position_m, tolerance.rotation_rad, tolerance.jacobian, tolerance.mass_matrix_relative,
              tolerance.bias_relative)
    disagreements = tuple(Disagreement(name, value, limit, q) for (name, (value, q)), limit in zip(worst.items(), limits))
    return ParityReport(arm.name, arm.tool.name, samples, disagreements, tolerance)


def parity_of(scene: Scene, arm: Arm, **options) -> ParityReport:
    """`parity` of `scene`'s arm (a plant built for the check alone) and `arm`."""
    return parity(Plant(scene), arm, **options)


def require_parity(report: ParityReport) -> ParityReport:
    """`report`, or a `ModelError` naming the worst quantity, by how much and where."""
    if report.ok:
        return report
    d = report.worst
    q_deg = ", ".join(f"{v:.1f}" for v in np.degrees(d.q_rad))
    raise ModelError(
        f"the plant (MuJoCo) and the controller's model (pinocchio) of {report.arm} disagree: {d.quantity} differs "
        f"by {d.value:.3g} (at most {d.limit:g} allowed), at q = ({q_deg}) deg",
        hint="the two read the same arm differently: check the arm's file (frames, inertias, a root body's "
        "placement) and its sidecar (docs/robots.md, 'The parity check')",
    )

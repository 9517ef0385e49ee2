"""The arm's parameters as typed values, loaded from the one parameter file.

`load_arm_params()` reads `sim/puma560.toml` (or a file the user names) and
checks it. Both the MuJoCo plant and the pinocchio model are built from the
`ArmParams` it returns, so they cannot disagree on a number.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, PlacedShape, Sphere, capsule_between, combined_inertia
from cosmos_lang.geometry.transforms import dh_fixed, modified_dh_fixed
from cosmos_lang.resources import sim_file
from cosmos_lang.robot.toml_reader import Table, load_toml

INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast")


class DHConvention(StrEnum):
    """Where a DH row puts frame {i}, the frame a link's data is given in; or no DH row at all (PLACEMENTS)."""

    STANDARD = "standard"  # A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i): {i} at the distal end of link i (the PUMA's)
    MODIFIED = "modified"  # Craig: A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i): {i} on joint i (Franka's)
    # No DH: `Link.placement` puts joint i's frame (z = its axis) in frame {i-1}; {i} is the joint frame turned
    # by q_i, as in the modified convention. For arms read from URDF / MJCF (robot/description.py), not TOML.
    PLACEMENTS = "placements"


PARAMETER_FILE_CONVENTIONS = (DHConvention.STANDARD, DHConvention.MODIFIED)  # what `dh_convention` may say


@dataclass(frozen=True)
class Link:
    """One link: its DH row, inertial data in DH frame {i}, motor, limits, shapes.

    With joint-side friction and armature given (the motor side unknown, as for the Panda), the
    motor values are those at the joint and `gear_ratio` is 1.

    With `convention` PLACEMENTS the DH row is unused (zeros) and `placement` is joint i's frame at
    q_i = 0 in frame {i-1} (the previous link's body frame; the world for link 1), its z axis the
    joint's axis; frame {i} is then the link's body, and its data is given there. Exactly the
    PLACEMENTS links have a placement.
    """

    name: str
    d_m: float
    a_m: float  # standard: a_i; modified: a_{i-1}, the row's own (Craig's table)
    alpha_rad: float  # standard: alpha_i; modified: alpha_{i-1}
    mass_kg: float
    com_m: tuple[float, float, float]  # in frame {i}
    inertia_kgm2: tuple[float, ...]  # about the COM, frame {i} axes: 3 principal, or 6: xx yy zz xy xz yz
    rotor_inertia_kgm2: float  # Jm, at the motor
    gear_ratio: float  # G
    viscous_motor_Nms: float  # B, at the motor [N m s/rad]
    coulomb_motor_Nm: tuple[float, float]  # (Tc+, Tc-), at the motor
    q_min_rad: float
    q_max_rad: float
    torque_limit_Nm: float
    shapes: tuple[PlacedShape, ...]  # collision shapes in frame {i}
    convention: DHConvention = DHConvention.STANDARD
    rate_limit_rad_s: float | None = None  # the joint's published velocity limit, if known
    placement: Pose | None = None  # T_previous_joint, with convention PLACEMENTS only (see above)
    # None: dry friction (Coulomb with stiction: MuJoCo's frictionloss, the PUMA's); a rate [rad/s]: a
    # smooth one, coulomb_Nm tanh(qd / this), as an identified sigmoid model has it (the Panda's, Gaz et al.)
    coulomb_smoothing_rad_s: float | None = None

    def __post_init__(self) -> None:
        if (self.placement is not None) != (self.convention is DHConvention.PLACEMENTS):
            raise ValueError(f"link {self.name!r}: a placement goes with, and only with, the PLACEMENTS convention")

    @property
    def X_distal(self) -> np.ndarray:
        """Standard DH: X_i = Tz(d_i) Tx(a_i) Rx(alpha_i), frame {i} seen from link i's joint frame."""
        return dh_fixed(self.d_m, self.a_m, self.alpha_rad)

    @property
    def X_body_frame(self) -> np.ndarray:
        """(4, 4) frame {i}, where the link's data is given, in the link's body (its joint frame turned by q_i):
        X_distal (standard), the identity (modified, placements)."""
        return self.X_distal if self.convention is DHConvention.STANDARD else np.eye(4)

    @property
    def X_previous_frame_joint(self) -> np.ndarray:
        """(4, 4) joint i's frame at q_i = 0 in frame {i-1}: the same frame (standard), Rx Tx Tz (modified),
        or the link's `placement`."""
        if self.convention is DHConvention.STANDARD:
            return np.eye(4)
        if self.placement is not None:
            return self.placement.matrix()
        return modified_dh_fixed(self.d_m, self.a_m, self.alpha_rad)

    @property
    def inertia_matrix_kgm2(self) -> np.ndarray:
        """(3, 3) the inertia about the COM in frame {i} axes."""
        I = self.inertia_kgm2
        if len(I) == 3:
            return np.diag(I)
        xx, yy, zz, xy, xz, yz = I
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    @property
    def armature_kgm2(self) -> float:
        """Rotor inertia reflected at the joint, Jm G^2."""
        return self.rotor_inertia_kgm2 * self.gear_ratio**2

    @property
    def viscous_Nms(self) -> float:
        """Viscous friction at the joint, B G^2 [N m s/rad]."""
        return self.viscous_motor_Nms * self.gear_ratio**2

    @property
    def coulomb_Nm(self) -> float:
        """Coulomb friction at the joint, mean(|Tc+|, |Tc-|) |G| [N m]."""
        tc_pos, tc_neg = self.coulomb_motor_Nm
        return 0.5 * (abs(tc_pos) + abs(tc_neg)) * abs(self.gear_ratio)


@dataclass(frozen=True)
class Tool:
    """A tool on the flange: solid parts (flange frame) and the tool point."""

    name: str
    description: str
    parts: tuple[PlacedShape, ...]
    T_flange_tool_point: Pose

    def mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass [kg], COM (3,) [m] and inertia about the COM (3, 3) [kg m^2], flange frame."""
        return combined_inertia(self.parts)


@dataclass(frozen=True)
class ArmParams:
    name: str
    source: Path
    gravity_m_s2: tuple[float, float, float]
    timestep_s: float
    integrator: str
    contact_solimp: tuple[float, float, float, float, float]
    collision_midphase: bool
    links: tuple[Link, ...]
    base_shapes: tuple[PlacedShape, ...]  # in the world frame
    T_6_flange: Pose  # the flange in the last DH frame {n} (frame {6} on the PUMA)
    configurations_rad: Mapping[str, tuple[float, ...]]
    tools: Mapping[str, Tool]
    # the poses a calibration passes through (runtime/identification.py; [calibration] poses_deg); none: it has none
    calibration_poses_rad: tuple[tuple[float, ...], ...] = ()
    # the force loop's defaults on this arm, (kp, ki [1/s], kv [1/s]) ([force_loop]); None: the PUMA's (setpoints.ForceGains)
    force_loop: tuple[float, float, float] | None = None

    @property
    def dof(self) -> int:
        return len(self.links)

    @property
    def convention(self) -> DHConvention:
        return self.links[0].convention

    def tool(self, name: str | Tool | None) -> Tool:
        """The tool called `name` (None means the bare flange); a `Tool` value is itself."""
        if isinstance(name, Tool):
            return name
        key = "none" if name is None else name
        if key not in self.tools:
            raise ModelError(
                f"unknown tool {key!r}",
                path=self.source,
                hint=f"the tools defined are: {', '.join(sorted(self.tools))}",
            )
        return self.tools[key]

    def configuration(self, name: str) -> np.ndarray:
        """(dof,) the named configuration [rad]."""
        if name not in self.configurations_rad:
            raise ModelError(
                f"unknown configuration {name!r}",
                path=self.source,
                hint=f"the named configurations are: {', '.join(self.configurations_rad)}",
            )
        return np.array(self.configurations_rad[name])


# The arms that ship with COSMOS, by the name a program or `--robot` gives them: their parameter files in sim/.
BUILT_IN_ARMS = MappingProxyType({"puma560": "puma560.toml", "panda": "panda.toml"})
DEFAULT_ARM = "puma560"


def default_params_path() -> Path:
    return sim_file(BUILT_IN_ARMS[DEFAULT_ARM])


def built_in_params_path(name: str) -> Path:
    """The parameter file of the built-in arm called `name` (puma560, panda); an unknown name is a `ModelError`."""
    if name not in BUILT_IN_ARMS:
        raise ModelError(f"unknown robot {name!r}", hint=f"the built-in robots are: {', '.join(BUILT_IN_ARMS)}; "
                         "for another arm, name its parameter file (docs/robots.md)")
    return sim_file(BUILT_IN_ARMS[name])


@lru_cache(maxsize=8)
def _load_cached(path: Path) -> ArmParams:
    return _parse(Table(load_toml(path), path))


def load_arm_params(path: str | Path | None = None) -> ArmParams:
    """Load and check an arm parameter file (default: the shipped PUMA 560)."""
    resolved = default_params_path() if path is None else Path(path).resolve()
    return _load_cached(resolved)


def _parse(top: Table) -> ArmParams:
    world, plant = top.table("world"), top.table("plant")
    integrator = plant.string("integrator", "implicitfast")
    if integrator not in INTEGRATORS:
        raise plant.error(f"unknown integrator {integrator!r}", "integrator", hint=f"use one of {', '.join(INTEGRATORS)}")
    convention_name = top.string("dh_convention", DHConvention.STANDARD.value)
    if convention_name not in PARAMETER_FILE_CONVENTIONS:
        raise top.error(f"unknown DH convention {convention_name!r}", "dh_convention", hint="standard or modified (Craig)")
    links = tuple(_parse_link(t, DHConvention(convention_name)) for t in top.tables("link"))
    if not links:
        raise top.error("no [[link]] entries", hint="describe each link in a [[link]] table")
    dof = len(links)
    configurations = {}
    config_table = top.table("configurations_deg", {})
    for key in config_table.keys():
        q = np.radians(config_table.vector(key, dof))
        for link, q_i in zip(links, q):
            if not link.q_min_rad - 1e-12 <= q_i <= link.q_max_rad + 1e-12:
                raise config_table.error(f"{link.name} angle {np.degrees(q_i):.3f} deg is outside its limits", key)
        configurations[key] = tuple(float(v) for v in q)
    tools = {key: _parse_tool(key, top.table("tools").table(key)) for key in top.table("tools").keys()}
    if "none" not in tools:
        raise top.error("the tools must include [tools.none], the bare flange", "tools")
    return ArmParams(
        name=top.string("name"),
        source=top.path,
        gravity_m_s2=world.vector("gravity_m_s2", 3),
        timestep_s=plant.number("timestep_s", positive=True),
        integrator=integrator,
        contact_solimp=_solimp(plant),
        collision_midphase=plant.boolean("collision_midphase", True),
        links=links,
        base_shapes=tuple(_parse_shape(t) for t in top.table("base").tables("shapes")),
        T_6_flange=Pose(top.table("flange").vector("position_m", 3)),
        configurations_rad=MappingProxyType(configurations),
        tools=MappingProxyType(tools),
        calibration_poses_rad=_parse_calibration(top, links),
        force_loop=_parse_force_loop(top),
    )


def _parse_force_loop(top: Table) -> tuple[float, float, float] | None:
    """[force_loop] kp, ki_1_s, kv_1_s: the arm's force-loop defaults (each >= 0)."""
    if "force_loop" not in top.data:
        return None
    t = top.table("force_loop")
    return (t.number("kp", nonnegative=True), t.number("ki_1_s", nonnegative=True), t.number("kv_1_s", nonnegative=True))


def _parse_calibration(top: Table, links: tuple[Link, ...]) -> tuple[tuple[float, ...], ...]:
    """[calibration] poses_deg: a list of configurations [deg], each within the joint limits."""
    table = top.table("calibration", {})
    if "poses_deg" not in table.data:
        return ()
    raw = table.data["poses_deg"]
    if not (isinstance(raw, list) and raw and all(isinstance(p, list) and len(p) == len(links) for p in raw)):
        raise table.error(f"poses_deg must be a list of configurations of {len(links)} angles each", "poses_deg")
    poses = []
    for pose in raw:
        try:
            q = np.radians(np.array(pose, dtype=float))
        except (TypeError, ValueError):
            raise table.error("poses_deg must hold numbers", "poses_deg") from None
        for link, q_i in zip(links, q):
            if not link.q_min_rad <= q_i <= link.q_max_rad:
                raise table.error(f"{link.name} angle {np.degrees(q_i):.3f} deg of a calibration pose is outside its limits", "poses_deg")
        poses.append(tuple(float(v) for v in q))
    return tuple(poses)


def _solimp(plant: Table) -> tuple[float, ...]:
    dmin, dmax, width, midpoint, power = plant.vector("contact_solimp", 5, [0.9, 0.95, 0.001, 0.5, 2.0])
    if not (0.0 <= dmin <= dmax < 1.0 and width > 0 and 0 < midpoint < 1 and power >= 1):
        raise plant.error(
            "contact_solimp must be [dmin, dmax, width, midpoint, power] with 0 <= dmin <= dmax < 1, width > 0",
            "contact_solimp",
        )
    return (dmin, dmax, width, midpoint, power)


def _parse_inertia(t: Table) -> tuple[float, ...]:
    """3 principal moments or a full tensor [xx, yy, zz, xy, xz, yz] [kg m^2], checked to be a rigid body's."""
    raw = t.data.get("inertia_kgm2")
    inertia = t.vector("inertia_kgm2", 6 if isinstance(raw, list) and len(raw) == 6 else 3)
    if len(inertia) == 3:
        moments = np.array(inertia)
    else:
        xx, yy, zz, xy, xz, yz = inertia
        moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    if min(moments) <= 0:
        raise t.error("principal moments of inertia must be > 0", "inertia_kgm2")
    a, b, c = sorted(float(m) for m in moments)
    if a + b < c * (1 - 1e-12):
        raise t.error(
            f"principal moments ({a:.6g}, {b:.6g}, {c:.6g}) break the triangle inequality ({a:.6g} + {b:.6g} < {c:.6g}): "
            "no rigid body has them",
            "inertia_kgm2",
            hint="raise the smaller moments (docs/model.md explains the fix used for link 3)",
        )
    return inertia


def _parse_limits(t: Table) -> tuple[float, float]:
    """[q_min, q_max] from q_limits_deg or q_limits_rad (as a datasheet gives them)."""
    if "q_limits_rad" in t.data:
        key, (q_min, q_max) = "q_limits_rad", t.vector("q_limits_rad", 2)
    else:
        key, (q_min, q_max) = "q_limits_deg", np.radians(t.vector("q_limits_deg", 2))
    if not q_min < q_max:
        raise t.error("the lower limit must be below the upper one", key)
    return float(q_min), float(q_max)


def _parse_drive(t: Table) -> dict:
    """The motor's data (rotor inertia, gear ratio, friction at the motor), or the same seen at the joint (G = 1)."""
    if "gear_ratio" in t.data:
        tc_pos, tc_neg = t.vector("coulomb_motor_Nm", 2)
        return dict(rotor_inertia_kgm2=t.number("rotor_inertia_kgm2", nonnegative=True), gear_ratio=t.number("gear_ratio"),
                    viscous_motor_Nms=t.number("viscous_motor_Nms", nonnegative=True), coulomb_motor_Nm=(tc_pos, tc_neg))
    for key in ("rotor_inertia_kgm2", "viscous_motor_Nms", "coulomb_motor_Nm"):
        if key in t.data:
            raise t.error(f"{key} is a motor's value: it needs the gear_ratio", key,
                          hint="give gear_ratio, or the values at the joint: armature_kgm2, viscous_Nms, coulomb_Nm")
    coulomb = t.number("coulomb_Nm", nonnegative=True)
    return dict(rotor_inertia_kgm2=t.number("armature_kgm2", 0.0, nonnegative=True), gear_ratio=1.0,
                viscous_motor_Nms=t.number("viscous_Nms", nonnegative=True), coulomb_motor_Nm=(coulomb, -coulomb))


def _parse_link(t: Table, convention: DHConvention) -> Link:
    q_min, q_max = _parse_limits(t)
    rate_limit = t.number("rate_limit_rad_s", positive=True) if "rate_limit_rad_s" in t.data else None
    return Link(
        name=t.string("name"),
        d_m=t.number("d_m"),
        a_m=t.number("a_m"),
        alpha_rad=float(np.radians(t.number("alpha_deg"))),
        mass_kg=t.number("mass_kg", positive=True),
        com_m=t.vector("com_m", 3),
        inertia_kgm2=_parse_inertia(t),
        **_parse_drive(t),
        q_min_rad=q_min,
        q_max_rad=q_max,
        torque_limit_Nm=t.number("torque_limit_Nm", positive=True),
        shapes=tuple(_parse_shape(s) for s in t.tables("shapes")),
        convention=convention,
        rate_limit_rad_s=rate_limit,
        coulomb_smoothing_rad_s=t.number("coulomb_smoothing_rad_s", positive=True) if "coulomb_smoothing_rad_s" in t.data else None,
    )


def _parse_tool(name: str, t: Table) -> Tool:
    parts = tuple(_parse_shape(p, with_mass=True) for p in t.tables("parts"))
    try:
        tool_point = Pose(t.vector("tool_point_m", 3), t.vector("tool_point_quat_wxyz", 4, [1.0, 0.0, 0.0, 0.0]))
    except ValueError as exc:
        raise t.error(str(exc), "tool_point_quat_wxyz") from None
    return Tool(name=name, description=t.string("description", ""), parts=parts, T_flange_tool_point=tool_point)


def _parse_shape(t: Table, with_mass: bool = False) -> PlacedShape:
    kind = t.string("kind")
    mass = t.number("mass_kg", 0.0, nonnegative=True) if with_mass else 0.0
    try:
        if kind == "capsule" and "from_m" in t.data:
            return capsule_between(t.vector("from_m", 3), t.vector("to_m", 3), t.number("radius_m"))
        pose = Pose(t.vector("position_m", 3, [0.0, 0.0, 0.0]), t.vector("quat_wxyz", 4, [1.0, 0.0, 0.0, 0.0]))
        if kind == "box":
            shape = Box(t.vector("half_extents_m", 3))
        elif kind == "cylinder":
            shape = Cylinder(t.number("radius_m"), t.number("half_length_m"))
        elif kind == "capsule":
            shape = Capsule(t.number("radius_m"), t.number("half_length_m"))
        elif kind == "sphere":
            shape = Sphere(t.number("radius_m"))
        elif kind == "cone":
            shape = Cone(t.number("radius_m"), t.number("height_m"))
        else:
            raise t.error(f"unknown shape kind {kind!r}", "kind", hint="use box, cylinder, capsule, sphere or cone")
    except ValueError as exc:
        raise t.error(str(exc)) from None
    if mass > 0 and not hasattr(shape, "inertia_about_centre"):
        raise t.error(f"a {kind} cannot carry mass", "mass_kg", hint="give the mass to a box, cylinder or sphere part")
    return PlacedShape(shape, pose, mass)

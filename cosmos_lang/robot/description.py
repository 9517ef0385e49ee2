"""A user's own arm: a URDF or MJCF file and its sidecar, read twice into the model and the plant.

`load_description("arm.urdf")` reads the file with pinocchio's parser (the controller's model) and
with MuJoCo's (the simulated arm), independently (robot/description_readers.py), and completes each
with the sidecar `arm.urdf.toml` next to it: what a description lacks (torque limits, friction,
the flange, named configurations, tools; docs/robots.md, "Your own arm"). Both become `ArmParams`
with joint placements (`DHConvention.PLACEMENTS`); plant/parity.py compares them before the arm
runs. Collision shapes are read once, by MuJoCo, and given to both.

A value both the sidecar and the file give: the plant keeps the file's (as MuJoCo read it), the
model takes the sidecar's. So a sidecar that contradicts its file is refused: an armature by the
parity check (it shows in the mass matrix), joint limits, torque limits, friction and rate limits
here, where the two sides are compared (the parity check does not see them). A 0 in the file
(damping, frictionloss, armature) counts as not given: neither parser tells a 0 from a missing one.
MuJoCo reads no velocity limit: the plant takes pinocchio's reading of URDF `<limit velocity>`.

pinocchio#2782: pinocchio 4.1's MJCF parser drops the pose of a jointless root body (the body under
<worldbody> carrying the arm); the installed 4.1.0 does. The loader corrects it: where pinocchio
puts that body at the identity and MuJoCo does not, the model's first joint (and frames fixed to the
world) are moved by MuJoCo's pose of it, the one number the model takes from MuJoCo's reading.
Uncorrected, the parity check refuses the arm (tests/robot/test_description.py shows both).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.choice import DESCRIPTION_SUFFIXES
from cosmos_lang.robot.description_readers import WORLD, ChainReading, is_mjcf, read_with_mujoco, read_with_pinocchio
# the parameter files' own readers, so that a sidecar's tools and [plant] read exactly as there
from cosmos_lang.robot.params import (INTEGRATORS, ArmParams, DHConvention, Link, Tool, _parse_tool, _solimp,
                                      load_arm_params)
from cosmos_lang.robot.toml_reader import Table, load_toml

CONTINUOUS_LIMIT_RAD = 2.0 * math.pi  # a continuous (unlimited) joint's limits: one turn either way
START_CONFIGURATION = "qdown"  # where a program starts unless it says `start at`
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+\Z")  # a TOML key that needs no quotes
_TOP_KEYS = ("name", "joints", "flange", "configurations_deg", "tools", "world", "plant")
_JOINT_KEYS = ("torque_limit_Nm", "viscous_Nms", "coulomb_Nm", "armature_kgm2", "rate_limit_rad_s", "q_limits_deg")
# (Link attribute, the sidecar's key as `Sidecar.joints` holds it, words): what the parity check cannot see
_COMPARED = (("q_min_rad", "q_limits_rad", "lower limit [rad]"), ("q_max_rad", "q_limits_rad", "upper limit [rad]"),
             ("torque_limit_Nm", "torque_limit_Nm", "torque limit [N m]"),
             ("viscous_Nms", "viscous_Nms", "viscous friction [N m s/rad]"),
             ("coulomb_Nm", "coulomb_Nm", "Coulomb friction [N m]"),
             ("rate_limit_rad_s", "rate_limit_rad_s", "rate limit [rad/s]"))


def sidecar_path(description: Path) -> Path:
    """arm.urdf -> arm.urdf.toml, arm.xml -> arm.xml.toml, next to it."""
    description = Path(description)
    return description.with_name(description.name + ".toml")


@dataclass(frozen=True)
class ArmDescription:
    """An arm read from `path` and its sidecar: `model` from pinocchio's parser, `plant` from MuJoCo's."""

    path: Path
    model: ArmParams  # the controller's model
    plant: ArmParams  # the simulated arm


@dataclass(frozen=True)
class Sidecar:
    """What the sidecar gives; per joint only the keys it has (q limits in rad, as `q_limits_rad`)."""

    path: Path
    name: str | None
    joints: Mapping[str, Mapping[str, float | tuple[float, float]]]
    flange_link: str | None  # None: the last joint's link
    T_link_flange: Pose
    configurations_rad: Mapping[str, tuple[float, ...]]
    tools: Mapping[str, Tool]
    world_and_plant: Mapping[str, object]  # ArmParams' gravity_m_s2, timestep_s, integrator, contact_solimp, ...


def load_description(path: str | Path) -> ArmDescription:
    """Read the URDF (.urdf) or MJCF (.xml) arm at `path` and its sidecar; every mistake is a `ModelError`.

    A serial chain of revolute joints, fixed joints and welded bodies merged into their parent. Position
    servos (MJCF actuators) are ignored: COSMOS gives each joint its own torque motor.
    """
    path = Path(path).resolve()
    if path.suffix.lower() not in DESCRIPTION_SUFFIXES:
        raise ModelError(f"not a URDF or MJCF file (its name ends in '{path.suffix}')", path=path,
                         hint="name a .urdf or an MJCF .xml file")
    if not path.is_file():
        raise ModelError("no such file", path=path)
    plant_reading, model_reading = read_with_mujoco(path), read_with_pinocchio(path)
    _require_same_chain(model_reading, plant_reading)
    model_reading = _restore_root_pose(model_reading, plant_reading)
    rates = [joint.rate_limit_rad_s for joint in model_reading.joints]  # MuJoCo reads none: the plant takes pinocchio's
    plant_reading = replace(plant_reading, joints=tuple(
        replace(joint, rate_limit_rad_s=rate) for joint, rate in zip(plant_reading.joints, rates)))
    sidecar = _read_sidecar(path, plant_reading)
    model = _arm_params(model_reading, sidecar, plant_reading, sidecar_first=True)
    plant = _arm_params(plant_reading, sidecar, plant_reading, sidecar_first=False)
    _require_agreement(model, plant, sidecar, [j.name for j in plant_reading.joints])
    return ArmDescription(path, model, plant)


def _require_same_chain(model: ChainReading, plant: ChainReading) -> None:
    if not plant.joints:
        raise ModelError("the arm has no joints", path=plant.path, hint="describe a chain of revolute joints")
    for what in ("name", "link_name"):
        a, b = ([getattr(joint, what) for joint in reading.joints] for reading in (model, plant))
        if a != b:
            raise ModelError(f"pinocchio and MuJoCo read different {'joints' if what == 'name' else 'links'}: "
                             f"({', '.join(a)}) and ({', '.join(b)})", path=plant.path,
                             hint="name every joint and link (body)")


def _restore_root_pose(model: ChainReading, plant: ChainReading) -> ChainReading:
    """The model with a jointless root body's pose that pinocchio's MJCF parser dropped (#2782) put back."""
    root = plant.root_body
    if not is_mjcf(model.path) or root is None or root not in model.frames:
        return model
    T_world_root = plant.frames[root][1]
    dropped = np.allclose(model.frames[root][1], np.eye(4), rtol=0.0, atol=1e-12)
    if not dropped or np.allclose(T_world_root, np.eye(4), rtol=0.0, atol=1e-12):
        return model  # pinocchio placed it (a fixed parser), or there is nothing to place
    first = replace(model.joints[0], T_parent_joint=T_world_root @ model.joints[0].T_parent_joint)
    frames = {name: (k, T_world_root @ T if k == WORLD else T) for name, (k, T) in model.frames.items()}
    return replace(model, joints=(first, *model.joints[1:]), frames=MappingProxyType(frames))


def _arm_params(reading: ChainReading, sidecar: Sidecar, shapes_from: ChainReading, *,
                sidecar_first: bool) -> ArmParams:
    """`reading` completed by `sidecar`; where both give a value, the sidecar's if `sidecar_first`, else the file's."""
    def pick(file_value, given: Mapping, key: str):
        if key not in given:
            return file_value
        return given[key] if sidecar_first or file_value is None else file_value

    links = []
    for joint, shapes in zip(reading.joints, shapes_from.link_shapes):
        given = sidecar.joints.get(joint.name, {})
        torque = pick(joint.torque_limit_Nm, given, "torque_limit_Nm")
        if torque is None:
            raise ModelError(f"joint {joint.name!r} has no torque limit: the file gives none", path=sidecar.path,
                             element=f"joints.{joint.name}",
                             hint=f"add `torque_limit_Nm = ...` to [joints.{joint.name}]")
        limits = pick(joint.q_limits_rad, given, "q_limits_rad")
        q_min, q_max = limits or (-CONTINUOUS_LIMIT_RAD, CONTINUOUS_LIMIT_RAD)
        coulomb = pick(joint.coulomb_Nm or None, given, "coulomb_Nm") or 0.0
        I = joint.inertia_kgm2
        links.append(Link(
            name=joint.link_name, d_m=0.0, a_m=0.0, alpha_rad=0.0,
            mass_kg=joint.mass_kg, com_m=tuple(float(v) for v in joint.com_m),
            inertia_kgm2=tuple(float(v) for v in (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])),
            rotor_inertia_kgm2=pick(joint.armature_kgm2 or None, given, "armature_kgm2") or 0.0, gear_ratio=1.0,
            viscous_motor_Nms=pick(joint.viscous_Nms or None, given, "viscous_Nms") or 0.0,
            coulomb_motor_Nm=(coulomb, -coulomb),
            q_min_rad=float(q_min), q_max_rad=float(q_max), torque_limit_Nm=float(torque), shapes=shapes,
            convention=DHConvention.PLACEMENTS, placement=Pose.from_matrix(joint.T_parent_joint),
            rate_limit_rad_s=pick(joint.rate_limit_rad_s, given, "rate_limit_rad_s"),
        ))
    for key, q in sidecar.configurations_rad.items():
        for link, q_i in zip(links, q):
            if not link.q_min_rad - 1e-12 <= q_i <= link.q_max_rad + 1e-12:
                raise ModelError(f"{link.name} angle {math.degrees(q_i):.3f} deg is outside its limits "
                                 f"[{math.degrees(link.q_min_rad):.3f}, {math.degrees(link.q_max_rad):.3f}] deg",
                                 path=sidecar.path, element=f"configurations_deg.{key}",
                                 hint="give each joint an angle within its limits (the file's, or the sidecar's)")
    return ArmParams(
        name=sidecar.name or reading.model_name or reading.path.stem, source=reading.path, links=tuple(links),
        base_shapes=shapes_from.base_shapes, T_6_flange=_flange(reading, sidecar),
        configurations_rad=sidecar.configurations_rad, tools=sidecar.tools, **sidecar.world_and_plant)


def _flange(reading: ChainReading, sidecar: Sidecar) -> Pose:
    """The flange in the last joint's frame: the sidecar's pose in its link (default: the last joint's link)."""
    last = len(reading.joints) - 1
    name = sidecar.flange_link or reading.joints[last].link_name
    on_last = ", ".join(n for n, (k, _) in reading.frames.items() if k == last)
    if name not in reading.frames or reading.frames[name][0] != last:
        moves = "is not in the file" if name not in reading.frames else "does not move with the last joint"
        raise ModelError(f"the flange's link {name!r} {moves}", path=sidecar.path, element="flange.link",
                         hint=f"name a link of the last joint ({reading.joints[last].name}): {on_last}")
    return Pose.from_matrix(reading.frames[name][1] @ sidecar.T_link_flange.matrix())


def _require_agreement(model: ArmParams, plant: ArmParams, sidecar: Sidecar, joint_names: list[str]) -> None:
    """Refuse the joint data the two sides disagree on: a sidecar contradicting its file, or the parsers each other."""
    for name, m, p in zip(joint_names, model.links, plant.links):
        for attr, key, words in _COMPARED:
            a, b = getattr(m, attr), getattr(p, attr)
            if a == b or (a is not None and b is not None and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)):
                continue
            a_text, b_text = ("none" if v is None else f"{v:g}" for v in (a, b))
            if key in sidecar.joints.get(name, {}):
                written = "q_limits_deg" if key == "q_limits_rad" else key
                raise ModelError(f"the sidecar contradicts the file: joint {name!r}: {words} {a_text} in the "
                                 f"sidecar, {b_text} in the file (as MuJoCo reads it)", path=sidecar.path,
                                 element=f"joints.{name}.{written}",
                                 hint="give in the sidecar only what the file lacks: remove the key, or fix the file")
            raise ModelError(f"pinocchio and MuJoCo read joint {name!r} differently: {words} {a_text} and {b_text}",
                             path=model.source, hint="write the value plainly in the file, or give it in the sidecar")


# --- the sidecar ---

def _read_sidecar(description: Path, reading: ChainReading) -> Sidecar:
    path = sidecar_path(description)
    if not path.is_file():
        raise ModelError(f"no sidecar {path.name} next to the file: it gives what the file lacks", path=description,
                         hint=f"write {path.name}, at least:\n{_minimal_sidecar(reading)}\n"
                              "  (docs/robots.md, 'Your own arm')")
    top = Table(load_toml(path), path)
    _known(top, _TOP_KEYS)
    names = [joint.name for joint in reading.joints]
    joints_table, joints = top.table("joints", {}), {}
    for name in joints_table.keys():
        if name not in names:
            raise joints_table.error(f"the file has no joint {name!r}", name,
                                     hint=f"its joints are: {', '.join(names)}")
        joints[name] = MappingProxyType(_joint_extras(joints_table.table(name)))
    flange = top.table("flange", {})
    _known(flange, ("link", "position_m", "quat_wxyz"))
    try:
        T_link_flange = Pose(flange.vector("position_m", 3, [0.0, 0.0, 0.0]),
                             flange.vector("quat_wxyz", 4, [1.0, 0.0, 0.0, 0.0]))
    except ValueError as exc:
        raise flange.error(str(exc), "quat_wxyz") from None
    puma = load_arm_params()  # the defaults: the PUMA's tools (given in the flange frame), world and plant
    return Sidecar(
        path=path, name=top.string("name") if "name" in top.data else None, joints=MappingProxyType(joints),
        flange_link=flange.string("link") if "link" in flange.data else None, T_link_flange=T_link_flange,
        configurations_rad=_configurations(top, len(names)), tools=_tools(top, puma),
        world_and_plant=_world_and_plant(top, puma),
    )


def _joint_extras(t: Table) -> dict:
    """A [joints.NAME] table: the keys it has, q limits in rad (`q_limits_rad`)."""
    _known(t, _JOINT_KEYS)
    given: dict = {}
    for key in ("torque_limit_Nm", "rate_limit_rad_s"):
        if key in t.data:
            given[key] = t.number(key, positive=True)
    for key in ("viscous_Nms", "coulomb_Nm", "armature_kgm2"):
        if key in t.data:
            given[key] = t.number(key, nonnegative=True)
    if "q_limits_deg" in t.data:
        q_min, q_max = np.radians(t.vector("q_limits_deg", 2))
        if not q_min < q_max:
            raise t.error("the lower limit must be below the upper one", "q_limits_deg")
        given["q_limits_rad"] = (float(q_min), float(q_max))
    return given


def _configurations(top: Table, dof: int) -> Mapping[str, tuple[float, ...]]:
    table = top.table("configurations_deg", {})
    if START_CONFIGURATION not in table.data:
        raise table.error(f"no `{START_CONFIGURATION}` configuration",
                          hint=f"add `{START_CONFIGURATION} = [...]` ({dof} angles [deg]): where a program starts "
                               "unless it says `start at`")
    return MappingProxyType({key: tuple(float(v) for v in np.radians(table.vector(key, dof))) for key in table.keys()})


def _tools(top: Table, puma: ArmParams) -> Mapping[str, Tool]:
    if "tools" not in top.data:
        return puma.tools
    tools = {key: _parse_tool(key, top.table("tools").table(key)) for key in top.table("tools").keys()}
    if "none" not in tools:
        raise top.error("the tools must include [tools.none], the bare flange", "tools")
    return MappingProxyType(tools)


def _world_and_plant(top: Table, puma: ArmParams) -> Mapping[str, object]:
    """[world] and [plant] as in a parameter file, the PUMA's values where not given."""
    world, plant = top.table("world", {}), top.table("plant", {})
    _known(world, ("gravity_m_s2",))
    _known(plant, ("timestep_s", "integrator", "contact_solimp", "collision_midphase"))
    integrator = plant.string("integrator", puma.integrator)
    if integrator not in INTEGRATORS:
        raise plant.error(f"unknown integrator {integrator!r}", "integrator",
                          hint=f"use one of {', '.join(INTEGRATORS)}")
    return MappingProxyType(dict(
        gravity_m_s2=world.vector("gravity_m_s2", 3, list(puma.gravity_m_s2)),
        timestep_s=plant.number("timestep_s", puma.timestep_s, positive=True),
        integrator=integrator,
        contact_solimp=_solimp(plant) if "contact_solimp" in plant.data else puma.contact_solimp,
        collision_midphase=plant.boolean("collision_midphase", puma.collision_midphase),
    ))


def _known(t: Table, keys: tuple[str, ...]) -> None:
    for key in t.keys():
        if key not in keys:
            raise t.error(f"unknown key {key!r}", key, hint=f"[{t.key or 'top level'}] takes: {', '.join(keys)}")


def _minimal_sidecar(reading: ChainReading) -> str:
    """The least sidecar for `reading`: the torque limits the file lacks and a start configuration in its limits."""
    lines = [f"name = {json.dumps(reading.model_name or reading.path.stem)}"]
    for joint in reading.joints:
        if joint.torque_limit_Nm is None:
            key = joint.name if _BARE_KEY.match(joint.name) else json.dumps(joint.name)
            lines += ["", f"[joints.{key}]", "torque_limit_Nm = ...  # the file gives none"]
    start = [0.0 if j.q_limits_rad is None or j.q_limits_rad[0] <= 0.0 <= j.q_limits_rad[1]
             else round(math.degrees(sum(j.q_limits_rad) / 2), 1) for j in reading.joints]
    angles = ", ".join(f"{v:g}" for v in start)
    lines += ["", "[configurations_deg]", f"{START_CONFIGURATION} = [{angles}]  # where a program starts"]
    return "\n".join("    " + line if line else "" for line in lines)

"""Add the PUMA 560, its force/torque sensor and a tool to a MuJoCo `MjSpec`.

Everything comes from `ArmParams` (sim/puma560.toml) placed through
`cosmos_lang.robot.kinematic_tree`, the same functions the pinocchio model uses.

Names in the compiled model:
- bodies `link1`..`link6`, joints `link1_joint`.., motors `link1_motor`..;
- body `tool` welded at the flange, with sites `ft_sensor` (the flange, the
  sensor frame) and `tool_point`; sites `frame1`..`frame6` at the DH frames;
- sensors `ft_force`, `ft_torque`: the wrench across the flange, in the
  `ft_sensor` frame.
"""

from __future__ import annotations

import mujoco
import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.kinematic_tree import T_last_body_flange, distal_in_body, inertial_in_body, joint_placements
from cosmos_lang.robot.params import ArmParams, Tool
from cosmos_lang.plant.geoms import BASE_RGBA, TOOL_RGBA, add_geom

TOOL_BODY = "tool"
SENSOR_SITE = "ft_sensor"
TOOL_POINT_SITE = "tool_point"
FORCE_SENSOR = "ft_force"
TORQUE_SENSOR = "ft_torque"
PAYLOAD_BODY = "payload"
PAYLOAD_RADIUS_M = 0.01


def _place(T: np.ndarray) -> dict:
    pose = Pose.from_matrix(T)
    return {"pos": list(pose.position_m), "quat": list(pose.quat_wxyz)}


def _set_inertial(body: mujoco.MjsBody, mass_kg: float, com_m: np.ndarray, inertia_kgm2: np.ndarray) -> None:
    body.explicitinertial = True
    body.mass = mass_kg
    if mass_kg == 0.0:  # a massless welded body (the bare flange): MuJoCo wants no inertia then
        return
    body.ipos = list(com_m)
    I = inertia_kgm2
    body.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]


def add_arm(spec: mujoco.MjSpec, params: ArmParams, tool: Tool, *, friction: bool = True, payload=None) -> None:
    """Add the arm carrying `tool` to `spec`'s world body; `friction` gives joints damping and Coulomb loss.

    `payload` (a `plant_draw.Payload`): a point mass welded to the tool, with no shape (MuJoCo needs an
    inertia: that of a solid 1 cm sphere).
    """
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    for k, placed in enumerate(params.base_shapes):
        add_geom(spec, spec.worldbody, f"base_{k}", placed, placed.pose.matrix(), arm=True, rgba=BASE_RGBA)

    parent = spec.worldbody
    for i, (link, T_parent_joint) in enumerate(zip(params.links, joint_placements(params)), start=1):
        body = parent.add_body(name=link.name, **_place(T_parent_joint))
        _set_inertial(body, *inertial_in_body(link))
        body.add_joint(
            name=f"{link.name}_joint",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 0.0, 1.0],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            range=[link.q_min_rad, link.q_max_rad],
            armature=link.armature_kgm2,
            damping=link.viscous_Nms if friction else 0.0,
            # a smooth Coulomb friction is no MuJoCo friction loss: the plant applies it (plant.py)
            frictionloss=link.coulomb_Nm if friction and link.coulomb_smoothing_rad_s is None else 0.0,
        )
        for k, placed in enumerate(link.shapes):
            add_geom(spec, body, f"{link.name}_{k}", placed, distal_in_body(link, placed.pose), arm=True)
        body.add_site(name=f"frame{i}", **_place(link.X_body_frame))
        spec.add_actuator(
            name=f"{link.name}_motor",
            target=f"{link.name}_joint",
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            ctrlrange=[-link.torque_limit_Nm, link.torque_limit_Nm],
        )  # a motor by default: force = ctrl, clamped at the torque limit
        parent = body

    tool_body = parent.add_body(name=TOOL_BODY, **_place(T_last_body_flange(params)))
    _set_inertial(tool_body, *tool.mass_properties())
    tool_body.add_site(name=SENSOR_SITE)
    tool_body.add_site(name=TOOL_POINT_SITE, **_place(tool.T_flange_tool_point.matrix()))
    for k, placed in enumerate(tool.parts):
        add_geom(spec, tool_body, f"tool_{k}", placed, placed.pose.matrix(), arm=True, rgba=TOOL_RGBA)
    if payload is not None and payload.mass_kg > 0:
        load = tool_body.add_body(name=PAYLOAD_BODY, pos=list(payload.position_m))
        _set_inertial(load, payload.mass_kg, np.zeros(3), np.eye(3) * 0.4 * payload.mass_kg * PAYLOAD_RADIUS_M**2)
    for name, kind in ((FORCE_SENSOR, mujoco.mjtSensor.mjSENS_FORCE), (TORQUE_SENSOR, mujoco.mjtSensor.mjSENS_TORQUE)):
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=SENSOR_SITE)

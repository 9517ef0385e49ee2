"""Build the controller's pinocchio model from `ArmParams` (the same source as the plant)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.kinematic_tree import T_last_body_flange, inertial_in_body, joint_placements
from cosmos_lang.robot.params import ArmParams, Tool


@dataclass(frozen=True)
class FrameIds:
    """pinocchio frame indices of the frames COSMOS uses."""

    frame6: int  # DH frame {6}, the wrist centre
    flange: int  # the mounting face, where the force/torque sensor sits
    tool_point: int  # the tool's operational point


def build_pinocchio_model(params: ArmParams, tool: Tool, T_6_tool_point: Pose | None = None) -> tuple[pin.Model, FrameIds]:
    """A pinocchio model of the arm carrying `tool`, rotor inertia in `model.armature`.

    The operational point is the tool's tool point, or `T_6_tool_point` (a pose in DH frame {6}) if given.
    """
    model = pin.Model()
    model.name = params.name
    model.gravity = pin.Motion(np.asarray(params.gravity_m_s2), np.zeros(3))
    parent_joint, parent_frame = 0, 0
    for link, placement in zip(params.links, joint_placements(params)):
        joint = model.addJoint(parent_joint, pin.JointModelRZ(), pin.SE3(placement), f"{link.name}_joint")
        mass, com, inertia = inertial_in_body(link)
        model.appendBodyToJoint(joint, pin.Inertia(mass, com, inertia), pin.SE3.Identity())
        joint_frame = model.addJointFrame(joint, parent_frame)
        parent_frame = model.addBodyFrame(link.name, joint, pin.SE3.Identity(), joint_frame)
        parent_joint = joint

    links = params.links
    model.armature = np.array([link.armature_kgm2 for link in links])
    model.damping = np.array([link.viscous_Nms for link in links])
    model.lowerPositionLimit = np.array([link.q_min_rad for link in links])
    model.upperPositionLimit = np.array([link.q_max_rad for link in links])
    model.effortLimit = np.array([link.torque_limit_Nm for link in links])

    last_joint, last_frame = parent_joint, parent_frame
    T_body_flange = T_last_body_flange(params)
    tool_mass, tool_com, tool_inertia = tool.mass_properties()
    if tool_mass > 0.0:
        model.appendBodyToJoint(
            last_joint, pin.Inertia(tool_mass, tool_com, tool_inertia), pin.SE3(T_body_flange)
        )

    def add_frame(name: str, T_body: np.ndarray) -> int:
        return model.addFrame(pin.Frame(name, last_joint, last_frame, pin.SE3(T_body), pin.FrameType.OP_FRAME))

    ids = FrameIds(
        frame6=add_frame("frame6", links[-1].X_body_frame),
        flange=add_frame("flange", T_body_flange),
        tool_point=add_frame(
            "tool_point",
            T_body_flange @ tool.T_flange_tool_point.matrix()
            if T_6_tool_point is None
            else links[-1].X_body_frame @ T_6_tool_point.matrix(),
        ),
    )
    return model, ids

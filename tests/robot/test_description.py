"""A user's arm from a URDF or MJCF file and its sidecar (robot/description.py), on the arms in tests/robot/data.

Tolerances: the two readings agree within `ParityTolerance` (1e-6) and in fact to rounding (1e-12); the
model's forward kinematics equals the URDF's chain multiplied out by hand to 1e-12 m and 1e-12 (rotation
entries); masses sum to 1e-12 kg.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cylinder, Sphere
from cosmos_lang.plant import Scene
from cosmos_lang.plant.parity import parity_of, require_parity
from cosmos_lang.plant.scene import compile_scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.description import CONTINUOUS_LIMIT_RAD, load_description, sidecar_path
from cosmos_lang.robot.params import DHConvention, Link, load_arm_params

DATA = Path(__file__).parent / "data"
URDF, MJCF = DATA / "arm4.urdf", DATA / "arm4.xml"
ROUNDING = 1e-12


def _parity(d, tool: str = "none"):
    return parity_of(Scene(params=d.plant, tool=d.plant.tool(tool)), Arm(tool, d.model))


def _copy(tmp_path: Path, source: Path, *, edit: tuple[str, str] | None = None, sidecar: str | None = None) -> Path:
    """`source` copied into tmp_path (one text replaced, if `edit`), with its sidecar or `sidecar`'s text."""
    text = source.read_text()
    if edit is not None:
        assert edit[0] in text
        text = text.replace(*edit)
    copy = tmp_path / source.name
    copy.write_text(text)
    if sidecar is None:
        shutil.copy(sidecar_path(source), sidecar_path(copy))
    else:
        sidecar_path(copy).write_text(sidecar)
    return copy


def test_the_sidecar_sits_next_to_the_file():
    assert sidecar_path(Path("arms/arm.urdf")) == Path("arms/arm.urdf.toml")
    assert sidecar_path(Path("arm.xml")) == Path("arm.xml.toml")


# --- the URDF arm ---

def test_the_urdf_arms_two_readings_agree():
    d = load_description(URDF)
    assert d.path == URDF.resolve() and d.model.name == d.plant.name == "Test arm (URDF)"
    assert d.model.dof == d.plant.dof == 4 and d.model.convention is DHConvention.PLACEMENTS
    for tool in ("none", "peg"):  # no [tools.*] in the sidecar: the PUMA's tools
        report = require_parity(_parity(d, tool))
        assert all(x.value < ROUNDING for x in report.disagreements), report.summary()


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx  # URDF: roll about x, pitch about y, yaw about z, fixed axes


def _about(axis, angle: float) -> np.ndarray:
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _T(R=np.eye(3), p=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _urdf_by_hand(q) -> tuple[list[np.ndarray], np.ndarray]:
    """Each joint's origin and axis in the world, and tool0's pose, at `q`: the file's numbers multiplied
    out, T = prod Trans(xyz) R(rpy) Rot(axis, q_i), fixed joints without the last factor."""
    T, joints, angles = np.eye(4), [], iter(q)
    for joint in ET.parse(URDF).getroot().iter("joint"):
        origin = joint.find("origin")
        xyz = [float(v) for v in origin.get("xyz").split()]
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        T = T @ _T(_rpy(*rpy), xyz)
        if joint.get("type") != "fixed":
            axis = np.array([float(v) for v in joint.find("axis").get("xyz").split()])
            joints.append((T[:3, 3].copy(), T[:3, :3] @ axis / np.linalg.norm(axis)))
            T = T @ _T(_about(axis, next(angles)))
    return joints, T


@pytest.mark.parametrize("q_deg", [[0, 0, 0, 0], [30, -45, 60, 90], [-120, 80, -20, -300], [170, -100, 140, 45]])
def test_the_urdf_models_kinematics_is_the_files_chain_multiplied_out(q_deg):
    d = load_description(URDF)
    arm, q = Arm("none", d.model), np.radians(q_deg)
    joints, T_world_tool0 = _urdf_by_hand(q)
    T_flange = T_world_tool0 @ _T(p=(0.0, 0.0, 0.01))  # the sidecar's flange: 1 cm out of tool0
    assert np.abs(arm.flange_pose(q) - T_flange).max() < ROUNDING
    pin.forwardKinematics(arm.model, arm.data, q)
    for i, (origin, axis) in enumerate(joints, start=1):  # each joint frame: on the axis, z along it
        assert np.abs(arm.data.oMi[i].translation - origin).max() < ROUNDING
        assert np.abs(arm.data.oMi[i].rotation[:, 2] - axis).max() < ROUNDING


def test_the_urdf_arms_masses_and_inertias():
    d = load_description(URDF)
    moving = {"link1": 2.0, "link2": 1.5, "link3": 0.8, "link4": 0.4 + 0.2}  # tool0 welded to link4; base_link fixed
    for params in (d.model, d.plant):
        assert [link.name for link in params.links] == list(moving)
        assert all(abs(link.mass_kg - moving[link.name]) < ROUNDING for link in params.links)
        assert abs(sum(link.mass_kg for link in params.links) - 4.9) < ROUNDING
    link1 = d.model.links[0]  # j1 turns about z: its frame is the URDF's link1 frame
    R = _rpy(0.1, 0.2, 0.3)
    I = np.array([[0.011, 0.001, -0.0005], [0.001, 0.012, 0.0002], [-0.0005, 0.0002, 0.009]])
    assert np.abs(np.array(link1.com_m) - [0.01, 0.02, 0.05]).max() < ROUNDING
    assert np.abs(link1.inertia_matrix_kgm2 - R @ I @ R.T).max() < ROUNDING


def test_the_urdf_arms_joint_data_comes_from_the_file_and_the_sidecar():
    d = load_description(URDF)
    for params in (d.model, d.plant):
        j1, j2, j3, j4 = params.links
        assert (j1.q_min_rad, j1.q_max_rad, j1.torque_limit_Nm, j1.rate_limit_rad_s) == (-2.9, 2.9, 50.0, 2.0)
        assert (j1.viscous_Nms, j1.coulomb_Nm, j2.viscous_Nms, j2.armature_kgm2) == (0.4, 0.3, 0.0, 0.0)
        assert (j3.torque_limit_Nm, j3.rate_limit_rad_s) == (20.0, 3.0)
        assert (j4.q_min_rad, j4.q_max_rad) == (-CONTINUOUS_LIMIT_RAD, CONTINUOUS_LIMIT_RAD)  # continuous
        assert (j4.torque_limit_Nm, j4.rate_limit_rad_s) == (10.0, 4.0)  # the sidecar's
        assert np.allclose(params.configuration("qdown"), np.radians([0, 30, -60, 0]), rtol=0, atol=1e-15)
        assert set(params.tools) == set(load_arm_params().tools)


def test_the_urdf_arms_shapes_are_its_primitives_and_meshes_are_skipped():
    d = load_description(URDF)
    for params in (d.model, d.plant):
        assert [type(s.shape) for s in params.base_shapes] == [Cylinder]
        assert [[type(s.shape) for s in link.shapes] for link in params.links] == [[Box], [Cylinder], [Sphere], []]
        box = params.links[0].shapes[0]
        assert box.shape.half_extents_m == pytest.approx((0.04, 0.03, 0.05))
        assert box.pose.position_m == pytest.approx((0.0, 0.0, 0.05))


# --- the MJCF arm: its root body's pose, pinocchio#2782 ---

def test_pinocchio_drops_the_mjcf_root_bodys_pose_and_the_loader_restores_it():
    """pinocchio 4.1.0 places j1 in the root body `base` as if `base` were at the origin (#2782); the loader
    puts MuJoCo's pose of `base` back (a pinocchio that places it itself is left alone)."""
    raw = pin.buildModelFromMJCF(str(MJCF)).jointPlacements[1]
    assert np.abs(raw.translation - [0.02, -0.01, 0.3]).max() < ROUNDING  # link1's pos in base, base's own dropped

    d = load_description(MJCF)
    T_world_base = _T(_about([0, 0, 1], math.radians(45.0)), (0.1, -0.05, 0.2))  # the file's pos, quat (45 deg about z)
    T_world_j1 = T_world_base @ _T(_about([0, 0, 1], 0.3), (0.02, -0.01, 0.3))
    for params in (d.model, d.plant):
        assert np.abs(params.links[0].placement.matrix() - T_world_j1).max() < ROUNDING
    report = require_parity(_parity(d, "stub"))
    assert all(x.value < ROUNDING for x in report.disagreements), report.summary()

    # uncorrected, the parity check refuses it
    dropped = dataclasses.replace(d.model.links[0], placement=Pose.from_matrix(raw.homogeneous))
    uncorrected = dataclasses.replace(d.model, links=(dropped, *d.model.links[1:]))
    report = parity_of(Scene(params=d.plant, tool="none"), Arm("none", uncorrected))
    with pytest.raises(ModelError, match="disagree: tool"):
        require_parity(report)


def test_the_mjcf_arms_joint_data_shapes_and_sidecar():
    d = load_description(MJCF)
    for params in (d.model, d.plant):
        assert [link.armature_kgm2 for link in params.links] == [0.01, 0.05, 0.01, 0.01]  # default class, j2's own
        assert [link.viscous_Nms for link in params.links] == [0.2] * 4
        assert [link.coulomb_Nm for link in params.links] == [0.3, 0.0, 0.0, 0.0]
        assert [link.torque_limit_Nm for link in params.links] == [50.0, 40.0, 20.0, 10.0]  # actuatorfrcrange; j4: sidecar
        assert params.links[3].q_min_rad == -CONTINUOUS_LIMIT_RAD
        assert abs(params.links[1].mass_kg - 1.6) < ROUNDING  # elbow_mount's 0.1 kg welded to link2
        shapes = [[type(s.shape) for s in link.shapes] for link in params.links]
        assert shapes == [[Box], [Capsule], [Sphere], []]  # link1's visual-only sphere skipped
        assert set(params.tools) == {"none", "stub"} and params.timestep_s == 0.002  # the sidecar's, not <option>'s
    model = compile_scene(Scene(params=d.plant))
    assert [model.actuator(k).name for k in range(model.nu)] == [f"link{i}_motor" for i in range(1, 5)]  # no servo1


def _euler(a: float, b: float, c: float) -> np.ndarray:
    return _about([1, 0, 0], a) @ _about([0, 1, 0], b) @ _about([0, 0, 1], c)  # MJCF's default eulerseq "xyz": intrinsic


def test_the_mjcf_arms_flange_at_zero_is_the_files_bodies_multiplied_out():
    d = load_description(MJCF)
    T = _T(_about([0, 0, 1], math.radians(45.0)), (0.1, -0.05, 0.2))  # base
    bodies = (((0.02, -0.01, 0.3), (0, 0, 0.3)), ((0.05, 0.04, 0.1), (0.2, -0.1, 0.4)),  # link1, link2
              ((0.3, 0.02, -0.03), (0, 0.25, 0)),  # elbow_mount, with link3 at its origin
              ((0.01, -0.02, 0.2), (0.3, 0, 0)), ((0, 0.01, 0.06), (0, 0, 1.0)))  # link4, tool0
    for pos, euler in bodies:
        T = T @ _T(_euler(*euler), pos)
    T_flange = T @ _T(_about([1, 0, 0], math.pi), (0.0, 0.0, 0.01))  # the sidecar's: 1 cm out, half a turn about x
    assert np.abs(Arm("none", d.model).flange_pose(np.zeros(4)) - T_flange).max() < ROUNDING


# --- a wrong sidecar ---

def test_a_sidecar_contradicting_the_files_armature_is_refused_by_the_parity_check(tmp_path):
    sidecar = sidecar_path(MJCF).read_text().replace("[joints.j4]", "[joints.j2]\narmature_kgm2 = 0.5\n\n[joints.j4]")
    d = load_description(_copy(tmp_path, MJCF, sidecar=sidecar))
    assert (d.model.links[1].armature_kgm2, d.plant.links[1].armature_kgm2) == (0.5, 0.05)  # the sidecar's, the file's
    with pytest.raises(ModelError, match=r"disagree: mass matrix \(relative\) differs by"):
        require_parity(_parity(d))


def test_a_sidecar_contradicting_the_files_damping_is_refused_when_loading(tmp_path):
    sidecar = sidecar_path(URDF).read_text() + "\n[joints.j1]\nviscous_Nms = 0.5\n"
    with pytest.raises(ModelError, match=r"contradicts the file: joint 'j1': viscous friction .* 0\.5 in the sidecar, "
                                         r"0\.4 in the file") as caught:
        load_description(_copy(tmp_path, URDF, sidecar=sidecar))
    assert caught.value.element == "joints.j1.viscous_Nms"


# --- clear errors ---

def test_a_missing_sidecar_is_refused_with_a_minimal_one(tmp_path):
    copy = tmp_path / URDF.name
    shutil.copy(URDF, copy)
    with pytest.raises(ModelError, match="no sidecar arm4.urdf.toml") as caught:
        load_description(copy)
    assert caught.value.path == copy and "[joints.j4]\n    torque_limit_Nm = ..." in caught.value.hint
    assert "qdown = [0, 0, 0, 0]" in caught.value.hint


@pytest.mark.parametrize("source, edit, sidecar_edit, message, where", [
    (URDF, ('name="j2" type="revolute"', 'name="j2" type="prismatic"'), None,
     "joint 'j2' is prismatic", "arm4.urdf"),
    (MJCF, ('<inertial pos="0 0 0.05" mass="3"', '<freejoint name="float"/><inertial pos="0 0 0.05" mass="3"'), None,
     "joint 'float' is floating", "arm4.xml"),
    (URDF, ('<parent link="link2"/><child link="link3"/>', '<parent link="link1"/><child link="link3"/>'), None,
     "joint 'j3' hangs on joint 'j1'.*the arm branches", "arm4.urdf"),
    (URDF, None, ("torque_limit_Nm = 10.0\n", ""), "joint 'j4' has no torque limit", "arm4.urdf.toml: joints.j4"),
    (URDF, None, ('link = "tool0"', 'link = "tool9"'), "the flange's link 'tool9' is not in the file",
     "arm4.urdf.toml: flange.link"),
    (URDF, None, ('link = "tool0"', 'link = "link3"'), "the flange's link 'link3' does not move with the last joint",
     "arm4.urdf.toml: flange.link"),
    (URDF, None, ("[joints.j4]", "[joints.j5]"), "the file has no joint 'j5'", "arm4.urdf.toml: joints.j5"),
    (URDF, None, ("rate_limit_rad_s", "rate_limit"), "unknown key 'rate_limit'", "arm4.urdf.toml: joints.j4.rate_limit"),
    (URDF, None, ("qdown", "qup"), "no `qdown` configuration", "arm4.urdf.toml: configurations_deg"),
    (URDF, None, ("qz = [0.0, 0.0, 0.0, 0.0]", "qz = [0.0, 0.0, 170.0, 0.0]"), "link3 angle 170.000 deg is outside",
     "arm4.urdf.toml: configurations_deg.qz"),
])
def test_mistakes_are_model_errors_naming_the_file(tmp_path, source, edit, sidecar_edit, message, where):
    sidecar = sidecar_path(source).read_text()
    if sidecar_edit is not None:
        assert sidecar_edit[0] in sidecar
        sidecar = sidecar.replace(*sidecar_edit)
    with pytest.raises(ModelError, match=message) as caught:
        load_description(_copy(tmp_path, source, edit=edit, sidecar=sidecar))
    assert caught.value.where == str(tmp_path / where) and caught.value.hint


def test_placements_are_for_descriptions_only(tmp_path):
    with pytest.raises(ValueError, match="placement"):
        dataclasses.replace(load_arm_params().links[0], placement=Pose())
    assert Link.__dataclass_fields__["placement"].default is None
    puma = load_arm_params().source.read_text()
    broken = tmp_path / "placements.toml"
    broken.write_text('dh_convention = "placements"\n' + puma)
    with pytest.raises(ModelError, match="unknown DH convention 'placements'"):
        load_arm_params(broken)

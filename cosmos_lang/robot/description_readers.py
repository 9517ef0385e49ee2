"""Two independent readings of a URDF or MJCF arm: pinocchio's parser and MuJoCo's, in one form.

Each reader turns what its parser built into a `ChainReading`: the serial chain of revolute joints,
each joint's frame (origin on the axis, z along it: a rotation taking z to the file's axis is folded
in) placed in the previous joint's frame, the inertia of everything welded to each link in that
frame, and the joint data the file gives. Nothing of one reading comes from the other. MuJoCo's
model is compiled, never stepped: placements are read from its arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import mujoco
import numpy as np
import pinocchio as pin

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cylinder, PlacedShape, Sphere
from cosmos_lang.geometry.transforms import matrix_from_quat

WORLD = -1  # the "joint" of a frame fixed to the world

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned"}
# (a part of pinocchio's joint class name, its kind in words), the first that matches; Planar before the P* prefix
_PINOCCHIO_KINDS = (("Planar", "planar"), ("Prismatic", "prismatic"), ("JointModelP", "prismatic"),
                    ("FreeFlyer", "floating (free)"), ("Spherical", "ball"), ("Composite", "several joints in one body"),
                    ("Translation", "translational"), ("Helical", "helical"), ("Universal", "universal"))
_MUJOCO_KINDS = {int(mujoco.mjtJoint.mjJNT_FREE): "floating (free)", int(mujoco.mjtJoint.mjJNT_BALL): "ball",
                 int(mujoco.mjtJoint.mjJNT_SLIDE): "prismatic (slide)"}
_SKIPPED_GEOMS = (mujoco.mjtGeom.mjGEOM_MESH, mujoco.mjtGeom.mjGEOM_HFIELD, mujoco.mjtGeom.mjGEOM_SDF)


@dataclass(frozen=True, eq=False)
class JointReading:
    """One revolute joint and its link as a parser read them; "not given" is None (or 0 for friction, armature)."""

    name: str
    link_name: str  # the link (URDF) or body (MJCF) it moves
    T_parent_joint: np.ndarray  # (4, 4) its frame at q = 0 in the previous joint's frame (the world for the first)
    mass_kg: float  # the link's and everything welded to it
    com_m: np.ndarray  # (3,) in the joint frame
    inertia_kgm2: np.ndarray  # (3, 3) about the COM, joint frame axes
    q_limits_rad: tuple[float, float] | None  # None: unlimited (a continuous joint)
    torque_limit_Nm: float | None
    viscous_Nms: float
    coulomb_Nm: float
    armature_kgm2: float
    rate_limit_rad_s: float | None


@dataclass(frozen=True, eq=False)
class ChainReading:
    """An arm as one parser read it."""

    parser: str  # "pinocchio" or "MuJoCo"
    path: Path
    model_name: str
    joints: tuple[JointReading, ...]
    frames: Mapping[str, tuple[int, np.ndarray]]  # link / body name -> (its joint's index or WORLD, (4, 4) pose there)
    link_shapes: tuple[tuple[PlacedShape, ...], ...]  # per joint, in its frame (MuJoCo's reading; pinocchio's: none)
    base_shapes: tuple[PlacedShape, ...]  # fixed to the world, in the world frame
    root_body: str | None = None  # MuJoCo's: the jointless body under the world that carries the chain, if any


def is_mjcf(path: Path) -> bool:
    return path.suffix.lower() == ".xml"


def frame_along(axis) -> np.ndarray:
    """(4, 4) the smallest rotation taking z to `axis` (the identity for z itself)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    v = np.array([-a[1], a[0], 0.0])  # z x a
    s, c = float(np.linalg.norm(v)), float(a[2])
    T = np.eye(4)
    if s < 1e-15:
        T[:3, :3] = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])  # -z: half a turn about x
        return T
    k = v / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    T[:3, :3] = np.eye(3) + s * K + (1.0 - c) * K @ K  # Rodrigues
    return T


def _inverse(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    inverse = np.eye(4)
    inverse[:3, :3], inverse[:3, 3] = R.T, -R.T @ p
    return inverse


def _unsupported(path: Path, joint: str, kind: str) -> ModelError:
    return ModelError(f"joint {joint!r} is {kind}: COSMOS drives a serial chain of revolute joints only", path=path,
                      hint="make it a revolute (hinge) joint, or fixed; a continuous joint is fine")


def _branching(path: Path, joint: str, parent: str) -> ModelError:
    return ModelError(f"joint {joint!r} hangs on {parent}, not on the previous joint's link: the arm branches",
                      path=path, hint="describe one serial chain from the base to the flange; weld any side branch")


def _one_line(exc: Exception) -> str:
    text = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
    return text or type(exc).__name__


# --- pinocchio ---

def read_with_pinocchio(path: Path) -> ChainReading:
    """The arm as pinocchio's URDF or MJCF parser builds it (fixed joints already merged into their parents)."""
    build = pin.buildModelFromMJCF if is_mjcf(path) else pin.buildModelFromUrdf
    try:
        model = build(str(path))
    except Exception as exc:  # pinocchio raises ValueError / RuntimeError with the parser's message
        raise ModelError(f"pinocchio cannot read the file: {_one_line(exc)}", path=path) from None
    q_neutral = pin.neutral(model)
    J_of = [np.eye(4)]  # joint frame (z = axis) in pinocchio's joint frame, by joint id; the universe's
    joints = []
    for i in range(1, model.njoints):
        name, joint = model.names[i], model.joints[i]
        kind = joint.shortname()
        if kind not in _REVOLUTE | _CONTINUOUS:
            words = next((w for key, w in _PINOCCHIO_KINDS if key in kind), f"a {kind} joint")
            raise _unsupported(path, name, words)
        if model.parents[i] != i - 1:
            parent = model.parents[i]
            raise _branching(path, name, "the world" if parent == 0 else f"joint {model.names[parent]!r}")
        data = joint.createData()
        joint.calc(data, q_neutral)
        J = frame_along(np.asarray(data.S).ravel()[3:])  # the motion subspace's angular part: the axis
        J_of.append(J)
        R, inertia = J[:3, :3], model.inertias[i]
        iq, iv = joint.idx_q, joint.idx_v
        low, high = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
        joints.append(JointReading(
            name=name,
            link_name=next(f.name for f in model.frames if f.parentJoint == i and f.type == pin.FrameType.BODY),
            T_parent_joint=_inverse(J_of[i - 1]) @ model.jointPlacements[i].homogeneous @ J,
            mass_kg=float(inertia.mass),
            com_m=R.T @ inertia.lever,
            inertia_kgm2=R.T @ inertia.inertia @ R,
            q_limits_rad=(low, high) if kind in _REVOLUTE and np.isfinite(low) and np.isfinite(high) else None,
            torque_limit_Nm=_given(model.effortLimit[iv]),
            viscous_Nms=float(model.damping[iv]),
            coulomb_Nm=float(model.friction[iv]),
            armature_kgm2=float(model.armature[iv]),
            rate_limit_rad_s=_given(model.velocityLimit[iv]),
        ))
    frames = {}
    for f in model.frames:
        if f.type == pin.FrameType.BODY:
            frames.setdefault(f.name, (f.parentJoint - 1, _inverse(J_of[f.parentJoint]) @ f.placement.homogeneous))
    return ChainReading("pinocchio", path, model.name, tuple(joints), frames, tuple(() for _ in joints), ())


def _given(value: float) -> float | None:
    """A limit pinocchio read, or None where the file gave none (pinocchio then has inf or 0)."""
    return float(value) if np.isfinite(value) and value > 0 else None


# --- MuJoCo ---

def read_with_mujoco(path: Path) -> ChainReading:
    """The arm as MuJoCo's URDF or MJCF parser builds it. Meshes are skipped (their files are not loaded);
    actuators, sensors, tendons and the rest are read by MuJoCo but not used."""
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # MuJoCo raises ValueError with the parser's message
        raise ModelError(f"MuJoCo cannot read the file: {_one_line(exc)}", path=path) from None
    spec.compiler.fusestatic = False  # keep welded bodies: the sidecar may name one as the flange
    for geom in list(spec.geoms):
        if geom.type in _SKIPPED_GEOMS:
            spec.delete(geom)
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    try:
        m = spec.compile()
    except Exception as exc:
        raise ModelError(f"MuJoCo cannot compile the file: {_one_line(exc)}", path=path) from None

    owner = [WORLD] * m.nbody  # the joint each body moves with
    T_owner_body = [np.eye(4)] * m.nbody
    joints: list[dict] = []
    root_body = None
    for b in range(1, m.nbody):
        parent = int(m.body_parentid[b])
        T = T_owner_body[parent] @ _pose(m.body_pos[b], m.body_quat[b])
        if m.body_jntnum[b] == 0:  # welded to its parent
            owner[b], T_owner_body[b] = owner[parent], T
            continue
        j = int(m.body_jntadr[b])
        name = m.joint(j).name or f"joint {j + 1}"
        if m.body_jntnum[b] > 1:
            raise _unsupported(path, name, "one of several joints in one body")
        if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise _unsupported(path, name, _MUJOCO_KINDS.get(int(m.jnt_type[j]), "not a hinge"))
        if owner[parent] != len(joints) - 1:
            on = "the world" if owner[parent] == WORLD else f"joint {joints[owner[parent]]['name']!r}"
            raise _branching(path, name, on)
        if m.qpos0[m.jnt_qposadr[j]] != 0.0:
            raise ModelError(f"joint {name!r} has a reference angle (ref): not supported", path=path,
                             hint="remove `ref` and turn the body by that angle instead")
        J = _pose(m.jnt_pos[j], (1.0, 0.0, 0.0, 0.0)) @ frame_along(m.jnt_axis[j])
        owner[b], T_owner_body[b] = len(joints), _inverse(J)
        if not joints:
            root = b
            while m.body_parentid[root] != 0:
                root = int(m.body_parentid[root])
            root_body = m.body(root).name if root != b else None
        dof = int(m.jnt_dofadr[j])
        low, high = m.jnt_actfrcrange[j]
        joints.append(dict(
            name=name, link_name=m.body(b).name or f"body {b}", T_parent_joint=T @ J,
            q_limits_rad=(float(m.jnt_range[j][0]), float(m.jnt_range[j][1])) if m.jnt_limited[j] else None,
            torque_limit_Nm=float(min(-low, high)) if m.jnt_actfrclimited[j] and min(-low, high) > 0 else None,
            viscous_Nms=float(m.dof_damping[dof]), coulomb_Nm=float(m.dof_frictionloss[dof]),
            armature_kgm2=float(m.dof_armature[dof]), rate_limit_rad_s=None,  # MuJoCo has no velocity limit
        ))

    parts: list[list] = [[] for _ in joints]
    for b in range(1, m.nbody):
        if owner[b] != WORLD and m.body_mass[b] > 0:
            T = T_owner_body[b] @ _pose(m.body_ipos[b], m.body_iquat[b])
            R = T[:3, :3]
            parts[owner[b]].append((float(m.body_mass[b]), T[:3, 3], R @ np.diag(m.body_inertia[b]) @ R.T))
    shapes: list[list[PlacedShape]] = [[] for _ in range(len(joints) + 1)]  # the last: the base's
    for g in range(m.ngeom):
        b = int(m.geom_bodyid[g])
        shape = _shape(m.geom_type[g], m.geom_size[g])
        if shape is not None and (m.geom_contype[g] or m.geom_conaffinity[g]):  # neither: a visual geom
            T_owner_geom = T_owner_body[b] @ _pose(m.geom_pos[g], m.geom_quat[g])
            shapes[owner[b]].append(PlacedShape(shape, Pose.from_matrix(T_owner_geom)))

    readings = []
    for k, joint in enumerate(joints):
        mass, com, inertia = _combined(parts[k])
        readings.append(JointReading(mass_kg=mass, com_m=com, inertia_kgm2=inertia, **joint))
    frames = {m.body(b).name: (owner[b], T_owner_body[b]) for b in range(m.nbody) if m.body(b).name}
    return ChainReading("MuJoCo", path, spec.modelname, tuple(readings), frames,
                        tuple(tuple(s) for s in shapes[:-1]), tuple(shapes[-1]), root_body)


def _pose(position, quat_wxyz) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = matrix_from_quat(quat_wxyz), position
    return T


def _shape(kind, size) -> Box | Cylinder | Capsule | Sphere | None:
    """A MuJoCo geom as a COSMOS shape; None for the kinds COSMOS has not (plane, ellipsoid)."""
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return Box(tuple(float(v) for v in size))
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return Cylinder(float(size[0]), float(size[1]))
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return Capsule(float(size[0]), float(size[1]))
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return Sphere(float(size[0]))
    return None


def _combined(parts: list) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, COM and inertia about it of (mass, COM, inertia about its own COM) parts in one frame."""
    mass = sum(p[0] for p in parts)
    if mass <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(p[0] * p[1] for p in parts) / mass
    inertia = np.zeros((3, 3))
    for m_kg, c, I in parts:
        r = c - com
        inertia += I + m_kg * (r @ r * np.eye(3) - np.outer(r, r))  # parallel axes
    return float(mass), com, inertia

"""`Plant`: the simulated PUMA 560. The only code that mutates MuJoCo state.

The plant takes joint torques and advances physics; it reports what a real
arm's sensors would (joint angles and rates, the wrist wrench) and, for
validation, what the simulator knows (poses, Jacobians, mass matrix, bias
torques, energy) at the current state.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from cosmos_lang.errors import ModelError, SimulationError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant.arm_spec import FORCE_SENSOR, SENSOR_SITE, TOOL_POINT_SITE, TORQUE_SENSOR
from cosmos_lang.plant.scene import Scene, compile_scene

if TYPE_CHECKING:
    from cosmos_lang.plant.compiled_step import StepHandles

_BAD_CTRL = int(mujoco.mjtWarning.mjWARN_BADCTRL)
_BAD_QPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BAD_QVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BAD_QACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


def _smooth_friction(scene: Scene) -> tuple[np.ndarray, np.ndarray] | None:
    """(Tc, v_s) per joint for an arm with a smooth Coulomb friction Tc tanh(qd / v_s) on some joints (Tc 0 on the
    others, whose friction MuJoCo's frictionloss models); None when no joint has one or friction is off."""
    links = scene.params.links
    if not scene.friction or all(link.coulomb_smoothing_rad_s is None for link in links):
        return None
    Tc = np.array([link.coulomb_Nm if link.coulomb_smoothing_rad_s is not None else 0.0 for link in links])
    v_s = np.array([link.coulomb_smoothing_rad_s or 1.0 for link in links])
    return Tc, v_s


class Plant:
    """A MuJoCo simulation of `scene` (default: the bare arm, friction on, 1 ms step)."""

    def __init__(self, scene: Scene | None = None):
        self.scene = scene if scene is not None else Scene()
        self.model = compile_scene(self.scene)
        self._data = mujoco.MjData(self.model)
        self.dof = len(self.scene.params.links)
        if self.model.nv != self.dof or self.model.nu != self.dof:
            raise ModelError(f"expected {self.dof} joints and motors, the model has {self.model.nv} and {self.model.nu}")
        self._sensor_site = self._id(mujoco.mjtObj.mjOBJ_SITE, SENSOR_SITE)
        self._force_adr = self.model.sensor_adr[self._id(mujoco.mjtObj.mjOBJ_SENSOR, FORCE_SENSOR)]
        self._torque_adr = self.model.sensor_adr[self._id(mujoco.mjtObj.mjOBJ_SENSOR, TORQUE_SENSOR)]
        self._warnings = self._data.warning.number  # a live view of MuJoCo's warning counters
        adjacent = self._torque_adr == self._force_adr + 3
        self._wrench = self._data.sensordata[self._force_adr : self._force_adr + 6] if adjacent else None
        # Views of the arm's part of the state and controls: the per-tick accessors stay cheap.
        self._qpos, self._qvel = self._data.qpos[: self.dof], self._data.qvel[: self.dof]
        self._ctrl = self._data.ctrl[: self.dof]
        self._actuator_force = self._data.actuator_force[: self.dof]
        self._smooth_friction = _smooth_friction(self.scene)  # (Tc, v_s) [N m, rad/s] of the joints that have one
        self.reset()

    def _id(self, kind: mujoco.mjtObj, name: str) -> int:
        index = mujoco.mj_name2id(self.model, kind, name)
        if index < 0:
            raise ModelError(f"the model has no {kind.name[6:].lower()} called {name!r}")
        return index

    @property
    def mujoco_data(self) -> mujoco.MjData:
        """MuJoCo's data, for reading only (benchmarks, viewers): only this class changes it."""
        return self._data

    # -- state ---------------------------------------------------------------

    @property
    def timestep_s(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def time_s(self) -> float:
        return float(self._data.time)

    @property
    def q(self) -> np.ndarray:
        """(n,) joint angles [rad]."""
        return self._qpos.copy()

    @property
    def qd(self) -> np.ndarray:
        """(n,) joint rates [rad/s]."""
        return self._qvel.copy()

    @property
    def applied_torque(self) -> np.ndarray:
        """(n,) motor torques of the last step after clamping at the limits [N m]."""
        return self._actuator_force.copy()

    def reset(self, q=None, qd=None) -> None:
        """Time 0, at rest at `q` (default: all joints 0), moving objects at their initial poses."""
        mujoco.mj_resetData(self.model, self._data)  # also clears MuJoCo's warning counters
        self.set_state(np.zeros(self.dof) if q is None else q, qd)

    def set_state(self, q, qd=None) -> None:
        """Put the arm at joint angles `q` [rad] and rates `qd` [rad/s], keeping the time."""
        q = np.asarray(q, dtype=float)
        qd = np.zeros(self.dof) if qd is None else np.asarray(qd, dtype=float)
        if q.shape != (self.dof,) or qd.shape != (self.dof,):
            raise SimulationError(f"expected {self.dof} joint angles and rates, got shapes {q.shape} and {qd.shape}")
        self._data.qpos[: self.dof] = q
        self._data.qvel[: self.dof] = qd
        self._data.ctrl[:] = 0.0
        mujoco.mj_forward(self.model, self._data)

    def step(self, tau, n_steps: int = 1) -> None:
        """Apply motor torques `tau` [N m] (clamped at the limits) for `n_steps` timesteps.

        Kept lean: it runs once per servo tick. MuJoCo counts a warning when a
        control is not finite (it zeroes it) or the state diverges (it resets
        the simulation); both are caught from those counters.
        """
        data = self._data
        try:
            self._ctrl[:] = tau
        except (ValueError, TypeError):
            raise SimulationError(f"torque command must be {self.dof} finite numbers, got {tau!r}") from None
        t0 = data.time
        if self._smooth_friction is not None:
            Tc, v_s = self._smooth_friction
            applied = data.qfrc_applied[: self.dof]
            for _ in range(n_steps):  # tau_f(qd) at each step's start (explicit: |dtau/dqd| dt << A_jj)
                applied[:] = -Tc * np.tanh(self._qvel / v_s)
                mujoco.mj_step(self.model, data)
        elif n_steps == 1:
            mujoco.mj_step(self.model, data)
        else:
            mujoco.mj_step(self.model, data, n_steps)
        warnings = self._warnings
        if warnings[_BAD_CTRL] or warnings[_BAD_QPOS] or warnings[_BAD_QVEL] or warnings[_BAD_QACC]:
            self._raise_warning(t0, tau)

    def compiled_handles(self) -> StepHandles | None:
        """What a compiled servo loop needs to step this plant as `step` does. None when it cannot: the two wrist
        sensors not side by side in MuJoCo's sensor data, a smooth Coulomb friction model (compiled_step.py says
        why), or the MuJoCo library not found; the loop then runs tick by tick."""
        from cosmos_lang.plant import compiled_step  # numba: only for a compiled loop

        if self._wrench is None or self._smooth_friction is not None or not compiled_step.AVAILABLE:
            return None
        return compiled_step.StepHandles(model_address=self.model._address, data_address=self._data._address,
                                         qpos=self._qpos, qvel=self._qvel, wrench=self._wrench, ctrl=self._ctrl,
                                         warnings=self._warnings)

    def arena_used(self) -> float:
        """The largest fraction of MuJoCo's arena (its stack and contact memory) used since the reset."""
        return self._data.maxuse_arena / max(self.model.narena, 1)

    def raise_step_warning(self, t0: float, tau) -> None:
        """Raise the SimulationError of a step (from `t0` [s], torque `tau`) after which MuJoCo counted a warning."""
        self._raise_warning(t0, tau)

    def _raise_warning(self, t0: float, tau) -> None:
        warnings = self._warnings
        bad_ctrl = bool(warnings[_BAD_CTRL])
        warnings[[_BAD_CTRL, _BAD_QPOS, _BAD_QVEL, _BAD_QACC]] = 0  # handled: the next event counts afresh
        if bad_ctrl:
            raise SimulationError(f"torque command must be {self.dof} finite numbers, got {np.asarray(tau)} (at t = {t0:.4f} s)")
        raise SimulationError(f"the simulation diverged after t = {t0:.4f} s (a non-finite or runaway state; MuJoCo reset it)")

    def set_object_pose(self, name: str, pose: Pose) -> None:
        """Move the moving (mocap) object `name` to `pose` in the world."""
        body = self._id(mujoco.mjtObj.mjOBJ_BODY, f"obj_{name}")
        mocap = self.model.body_mocapid[body]
        if mocap < 0:
            raise SimulationError(f"object {name!r} is fixed; declare it moving to move it")
        self._data.mocap_pos[mocap] = pose.position_m
        self._data.mocap_quat[mocap] = pose.quat_wxyz
        mujoco.mj_kinematics(self.model, self._data)

    # -- sensing -------------------------------------------------------------

    def wrench_on_tool(self) -> np.ndarray:
        """(6,) [fx fy fz tx ty tz] [N, N m]: what the flange exerts on the tool, in the sensor frame.

        The wrench is taken about the sensor origin (the flange centre). With
        no contact and the arm at rest it holds the tool's weight up (the
        force points against gravity); in contact it is what the robot
        applies to the environment through the tool, plus that weight.
        """
        # MuJoCo's force and torque sensors give what the parent body (the
        # flange) exerts on the child (the tool) in the site frame: this sign.
        if self._wrench is not None:  # the two sensors are adjacent: one view (this runs every tick)
            return self._wrench.copy()
        sensordata = self._data.sensordata
        return np.concatenate([sensordata[self._force_adr : self._force_adr + 3], sensordata[self._torque_adr : self._torque_adr + 3]])

    def contacts(self) -> list[tuple[str, str, float]]:
        """Active contacts as (geom, geom, signed distance [m], negative = penetration)."""
        pairs = []
        for contact in self._data.contact[: self._data.ncon]:
            names = (mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}" for g in contact.geom)
            pairs.append((*names, float(contact.dist)))
        return pairs

    def deepest_contact(self) -> tuple[str, str, float] | None:
        """The contact with the smallest signed distance (geom, geom, [m]), or None without contacts."""
        n = self._data.ncon
        if n == 0:
            return None
        dist = self._data.contact.dist[:n]
        k = int(np.argmin(dist))
        names = (mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}" for g in self._data.contact.geom[k])
        return (*names, float(dist[k]))

    def joint_limit_active(self) -> bool:
        """Whether MuJoCo's joint-limit constraint acts on any joint now (the arm is at a stop)."""
        types = self._data.efc_type[: self._data.nefc]
        return bool(np.any(types == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT))

    def contact_force_on(self, object_name: str) -> np.ndarray:
        """(3,) total contact force the arm and its tool exert on the object `object_name`, world [N].

        The simulator's own account of the contact (not a sensor): for validating force control.
        """
        body = self._id(mujoco.mjtObj.mjOBJ_BODY, f"obj_{object_name}")
        total, local = np.zeros(3), np.zeros(6)
        for i, contact in enumerate(self._data.contact[: self._data.ncon]):
            bodies = self.model.geom_bodyid[contact.geom]
            if body not in bodies:
                continue
            mujoco.mj_contactForce(self.model, self._data, i, local)
            # local[:3] is in the contact frame (rows of contact.frame), the force geom1 exerts on geom2
            force = contact.frame.reshape(3, 3).T @ local[:3]
            total += force if bodies[1] == body else -force
        return total

    def apply_force(self, force_world_N, point_world_m, body: str = "tool") -> None:
        """Push body `body` with a force [N] at a world point [m] until changed (a disturbance)."""
        index = self._id(mujoco.mjtObj.mjOBJ_BODY, body)
        force = np.asarray(force_world_N, dtype=float)
        lever = np.asarray(point_world_m, dtype=float) - self._data.xipos[index]  # xfrc acts at the COM
        self._data.xfrc_applied[index, :3] = force
        self._data.xfrc_applied[index, 3:] = np.cross(lever, force)

    def clear_applied_forces(self) -> None:
        self._data.xfrc_applied[:] = 0.0

    def sensor_pose(self) -> np.ndarray:
        """(4, 4) T_world_sensor: the force/torque sensor frame (the flange)."""
        return self._site_pose(self._sensor_site)

    # -- what the simulator knows (for validation) ---------------------------

    def site_pose(self, name: str) -> np.ndarray:
        """(4, 4) world pose of a site (`frame1`..`frame{n}`, `ft_sensor`, `tool_point`)."""
        return self._site_pose(self._id(mujoco.mjtObj.mjOBJ_SITE, name))

    def _site_pose(self, site: int) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self._data.site_xmat[site].reshape(3, 3)
        T[:3, 3] = self._data.site_xpos[site]
        return T

    def frame6_pose(self) -> np.ndarray:
        """(4, 4) the last DH frame ({6} on the PUMA) from the simulator."""
        return self.site_pose(f"frame{self.dof}")

    def tool_pose(self) -> np.ndarray:
        """(4, 4) T_world_tool from the simulator."""
        return self.site_pose(TOOL_POINT_SITE)

    def site_jacobian(self, name: str) -> np.ndarray:
        """(6, n) geometric Jacobian of a site's origin, world axes, rows [v; w]."""
        jacp, jacr = np.zeros((3, self.model.nv)), np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self._data, jacp, jacr, self._id(mujoco.mjtObj.mjOBJ_SITE, name))
        return np.vstack([jacp, jacr])[:, : self.dof]

    def mass_matrix(self) -> np.ndarray:
        """(n, n) joint-space inertia at the current state, armature included [kg m^2]."""
        M = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self._data, M)
        return M[: self.dof, : self.dof]

    def bias_torque(self) -> np.ndarray:
        """(n,) Coriolis + centrifugal + gravity torque at the current state [N m]."""
        return self._data.qfrc_bias[: self.dof].copy()

    def energy(self) -> tuple[float, float]:
        """(potential, kinetic) energy of the current state [J]."""
        mujoco.mj_energyPos(self.model, self._data)
        mujoco.mj_energyVel(self.model, self._data)
        return float(self._data.energy[0]), float(self._data.energy[1])

"""The peer: the usual Python operational-space controller, measured side by side.

Every tick it recomputes everything with MuJoCo's own functions, as the
common open-source implementations do (robosuite's OSC and its relatives):
mj_jacSite, mj_fullM, an explicit inverse for Lambda = (J M^-1 J^T)^-1, and
qfrc_bias for gravity and Coriolis; the orientation error is their
cross-product form. It reads the plant's MuJoCo data and changes nothing.
"""

from __future__ import annotations

import mujoco
import numpy as np

from cosmos_lang.plant.plant import Plant


class PeerOSC:
    def __init__(self, plant: Plant, site: str, kp_1_s2: float = 100.0, kv_1_s: float = 20.0):
        self.model, self.data = plant.model, plant.mujoco_data
        self.site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, site)
        self.nv = self.model.nv
        self.kp, self.kv = kp_1_s2, kv_1_s
        self.jacp, self.jacr = np.zeros((3, self.nv)), np.zeros((3, self.nv))
        self.M = np.zeros((self.nv, self.nv))

    def torque(self, position_d: np.ndarray, rotation_d: np.ndarray) -> np.ndarray:
        m, d = self.model, self.data
        mujoco.mj_jacSite(m, d, self.jacp, self.jacr, self.site)
        mujoco.mj_fullM(m, d, self.M)
        J = np.vstack([self.jacp, self.jacr])
        M_inv = np.linalg.inv(self.M)
        Lambda = np.linalg.inv(J @ M_inv @ J.T)
        R = d.site_xmat[self.site].reshape(3, 3)
        error = np.empty(6)
        error[:3] = position_d - d.site_xpos[self.site]
        error[3:] = 0.5 * (np.cross(R[:, 0], rotation_d[:, 0]) + np.cross(R[:, 1], rotation_d[:, 1]) + np.cross(R[:, 2], rotation_d[:, 2]))
        F = Lambda @ (self.kp * error - self.kv * (J @ d.qvel))
        return J.T @ F + d.qfrc_bias

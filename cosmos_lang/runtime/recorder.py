"""`Recorder`: the executor's per-tick log, grown as the run goes, turned into a `Recording` at the end.

Everything is kept from the first tick, so a run that fails (a fault, a
guard, Ctrl-C) still yields its recording up to that point.
"""

from __future__ import annotations

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.recording.recording import CHANNELS, Recording
from cosmos_lang.setpoints.obstacles import Obstacle


class Recorder:
    def __init__(self, obstacles: tuple[Obstacle, ...], capacity: int = 4096):
        self.obstacles = obstacles
        self.k = len(obstacles)
        self.n = 0
        self._arrays = {name: self._empty(name, capacity) for name in CHANNELS}
        self.events: list[dict] = []
        self._static_poses = [None if o.moving else o.pose for o in obstacles]

    def _empty(self, name: str, capacity: int) -> np.ndarray:
        shape, dtype, _ = CHANNELS[name]
        return np.zeros((capacity, *(self.k if d == "k" else d for d in shape)), dtype=dtype)

    def _grow(self) -> None:
        for name, array in self._arrays.items():
            bigger = self._empty(name, 2 * len(array))
            bigger[: len(array)] = array
            self._arrays[name] = bigger

    def tick(self, t_s: float, out: np.ndarray, row: np.ndarray, compliance_row: np.ndarray, instruction: int, line: int,
             parameter_tick: bool, saturated: bool, clearance_m: np.ndarray, tau_applied_Nm: np.ndarray) -> None:
        """Log one servo tick: `out` is the kernel's log line, `row` the setpoint row it tracked."""
        if self.n == len(self._arrays["time_s"]):
            self._grow()
        a, i = self._arrays, self.n
        a["time_s"][i] = t_s
        a["q_rad"][i] = out[K.O_Q : K.O_Q + 6]
        a["qd_rad_s"][i] = out[K.O_QD : K.O_QD + 6]
        a["tau_commanded_Nm"][i] = out[K.O_TAU : K.O_TAU + 6]
        a["tau_unsaturated_Nm"][i] = out[K.O_RAW : K.O_RAW + 6]
        a["tau_applied_Nm"][i] = tau_applied_Nm
        a["saturated"][i] = saturated
        a["position_m"][i] = out[K.O_POS : K.O_POS + 3]
        a["rotation"][i] = out[K.O_ROT : K.O_ROT + 9].reshape(3, 3)
        a["desired_position_m"][i] = row[K.R_P : K.R_P + 3]
        a["desired_rotation"][i] = row[K.R_R : K.R_R + 9].reshape(3, 3)
        a["error"][i] = out[K.O_ERR : K.O_ERR + 6]
        a["wrench_frame"][i] = out[K.O_WRENCH : K.O_WRENCH + 6]
        a["wrench_world"][i] = out[K.O_WRENCH_WORLD : K.O_WRENCH_WORLD + 6]
        a["desired_wrench"][i] = compliance_row[K.C_FD : K.C_FD + 6] * (1.0 - compliance_row[K.C_SEL : K.C_SEL + 6])
        a["selection"][i] = out[K.O_SEL : K.O_SEL + 6]
        a["instruction"][i] = instruction
        a["line"][i] = line
        a["parameter_tick"][i] = parameter_tick
        if self.k:
            a["clearance_m"][i] = clearance_m
            for j, obstacle in enumerate(self.obstacles):
                pose = self._static_poses[j] or obstacle.pose_at(t_s)[0]
                a["obstacle_position_m"][i, j] = pose.position_m
                a["obstacle_quat_wxyz"][i, j] = pose.quat_wxyz
        self.n += 1

    def latest(self) -> dict[str, np.ndarray] | None:
        """The last tick logged, channel by channel (copies), or None before the first."""
        if self.n == 0:
            return None
        return {name: array[self.n - 1].copy() for name, array in self._arrays.items()}

    def event(self, t_s: float, kind: str, instruction: int, line: int, message: str, **details) -> dict:
        """Note something that happened (a segment started or ended, a condition fired, a fault)."""
        event = {"time_s": float(t_s), "kind": kind, "instruction": int(instruction), "line": int(line), "message": message, **details}
        self.events.append(event)
        return event

    def recording(self, expectations: list[dict], meta: dict) -> Recording:
        channels = {name: array[: self.n].copy() for name, array in self._arrays.items()}
        return Recording(channels, list(self.events), list(expectations), dict(meta))

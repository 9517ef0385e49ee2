"""`Recorder`: the executor's per-tick log, grown as the run goes, turned into a `Recording` at the end.

Everything is kept from the first tick, so a run that fails (a fault, a
guard, Ctrl-C) still yields its recording up to that point. Each tick stores
the controller's raw lines (its log line, the setpoint row, the force
setpoint and selection) with a few scalars, so logging costs a handful of
copies per servo tick. The raw lines fill a chunk of CHUNK_TICKS ticks; a full
chunk is decoded into the recording's channels (`CHANNELS`), which go to a
`ChannelStore` (on disk until the run ends), and its space is used again: a
long run holds its channels once, at the end, and one chunk of raw lines.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.recording.meta import RecordingMeta
from cosmos_lang.recording.recording import CHANNELS, Recording
from cosmos_lang.runtime.channel_store import ChannelStore
from cosmos_lang.setpoints.obstacles import Obstacle



class EventKind(StrEnum):
    """What an event of the recording says happened (docs/recording.md, "events"): its `kind` field."""

    SETTLE = "settle"  # the start configuration is held and the wrist sensor zeroed
    START = "start"  # a motion segment starts
    CONDITION = "condition"  # an `until` condition ended the segment
    BRAKE = "brake"  # a stopped motion's setpoint brakes to rest along its path
    END = "end"  # a segment ended (with its `outcome`)
    SAFE_STOP = "safe stop"  # a guard tripped: the pose is held
    CAPTURE = "capture"  # `here NAME` ran
    EXPECT = "expect"  # an expectation was checked (with `passed`)
    PRINT = "print"  # a `print` ran
    SATURATION = "saturation"  # a stretch with a motor torque at its limit ended
    STOP = "stop"  # `stop` ended the run
    FAULT = "fault"  # a fault or an internal error ended the run between motions
    INTERRUPTED = "interrupted"  # a signal ended the run between motions


# per tick: time, instruction, line, parameter tick, saturated
_T, _INSTRUCTION, _LINE, _PARAMETERS, _SATURATED, _SCALARS = 0, 1, 2, 3, 4, 5


CHUNK_TICKS = 16_384  # raw lines kept before they are decoded into channels: 16 s at 1 kHz, about 16 MB (PUMA)


class Recorder:
    def __init__(self, obstacles: tuple[Obstacle, ...], layout: K.JointLayout, chunk_ticks: int | None = None):
        self.obstacles = obstacles
        self.layout = layout  # the servo's buffers for the arm's joints
        self.k = len(obstacles)
        self.n = 0  # ticks logged
        self._store = ChannelStore()  # the ticks decoded; the raw chunk holds the ticks after them
        chunk_ticks = CHUNK_TICKS if chunk_ticks is None else chunk_ticks
        self._out = np.zeros((chunk_ticks, layout.OUT_SIZE))
        self._row = np.zeros((chunk_ticks, K.ROW_SIZE))
        self._force = np.zeros((chunk_ticks, 12))  # the compliance row's desired wrench and selection
        self._scalars = np.zeros((chunk_ticks, _SCALARS))
        self._tau_applied = np.zeros((chunk_ticks, layout.n))
        self._clearance = np.zeros((chunk_ticks, self.k))
        self.events: list[dict] = []

    def _decode_chunk(self) -> None:
        """Move the raw chunk's ticks into the store as channels; the chunk starts empty again."""
        self._store.append(self._decode(0, self.n - self._decoded))

    @property
    def _decoded(self) -> int:
        # (the store's own count: an interrupt between its append and a count kept here would store a chunk twice)
        return self._store.ticks

    def tick(self, t_s: float, out: np.ndarray, row: np.ndarray, compliance_row: np.ndarray, instruction: int, line: int,
             parameter_tick: bool, saturated: bool, clearance_m: np.ndarray, tau_applied_Nm: np.ndarray) -> None:
        """Log one servo tick: `out` is the kernel's log line, `row` the setpoint row it tracked."""
        i = self.n - self._decoded
        if i == len(self._out):
            self._decode_chunk()
            i = 0
        self._out[i] = out
        self._row[i] = row
        self._force[i, :6] = compliance_row[K.C_FD : K.C_FD + 6]
        self._force[i, 6:] = compliance_row[K.C_SEL : K.C_SEL + 6]
        self._scalars[i] = (t_s, instruction, line, parameter_tick, saturated)
        self._tau_applied[i] = tau_applied_Nm
        if self.k:
            self._clearance[i] = clearance_m
        self.n += 1

    def event(self, t_s: float, kind: EventKind, instruction: int, line: int, message: str, **details) -> dict:
        """Note something that happened (a segment started or ended, a condition fired, a fault)."""
        event = {"time_s": float(t_s), "kind": kind, "instruction": int(instruction), "line": int(line), "message": message, **details}
        self.events.append(event)
        return event

    def channels(self, start: int = 0, stop: int | None = None) -> dict[str, np.ndarray]:
        """Ticks [start, stop) as the recording's channels (new arrays), clamped to the ticks logged."""
        start = min(max(start, 0), self.n)
        stop = self.n if stop is None else min(max(stop, start), self.n)
        if start >= self._decoded:  # all in the raw chunk (the latest ticks, as a live view asks)
            return self._decode(start - self._decoded, stop - self._decoded)
        stored = self._store.read(start, stop)
        if stop <= self._decoded:
            return stored
        raw = self._decode(0, stop - self._decoded)
        return {name: np.concatenate([stored[name], raw[name]]) for name in CHANNELS}

    def _decode(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Rows [start, stop) of the raw chunk as channels (new arrays)."""
        out, row, s = self._out[start:stop], self._row[start:stop], self._scalars[start:stop]
        n, k, L = len(out), self.k, self.layout
        c = {
            "time_s": s[:, _T].copy(),
            "q_rad": out[:, L.O_Q : L.O_Q + L.n].copy(),
            "qd_rad_s": out[:, L.O_QD : L.O_QD + L.n].copy(),
            "tau_commanded_Nm": out[:, K.O_TAU : K.O_TAU + L.n].copy(),
            "tau_unsaturated_Nm": out[:, L.O_RAW : L.O_RAW + L.n].copy(),
            "tau_applied_Nm": self._tau_applied[start:stop].copy(),
            "saturated": s[:, _SATURATED] != 0.0,
            "position_m": out[:, K.O_POS : K.O_POS + 3].copy(),
            "rotation": out[:, K.O_ROT : K.O_ROT + 9].reshape(n, 3, 3).copy(),
            "desired_position_m": row[:, K.R_P : K.R_P + 3].copy(),
            "desired_rotation": row[:, K.R_R : K.R_R + 9].reshape(n, 3, 3).copy(),
            "error": out[:, K.O_ERR : K.O_ERR + 6].copy(),
            "wrench_frame": out[:, K.O_WRENCH : K.O_WRENCH + 6].copy(),
            "wrench_world": out[:, K.O_WRENCH_WORLD : K.O_WRENCH_WORLD + 6].copy(),
            # the force setpoint where the selection gives the axis to force control
            "desired_wrench": self._force[start:stop, :6] * (1.0 - self._force[start:stop, 6:]),
            "selection": out[:, K.O_SEL : K.O_SEL + 6].copy(),
            "instruction": s[:, _INSTRUCTION].astype("i4"),
            "line": s[:, _LINE].astype("i4"),
            "parameter_tick": s[:, _PARAMETERS] != 0.0,
            "clearance_m": self._clearance[start:stop].copy(),
            "obstacle_position_m": np.zeros((n, k, 3)),
            "obstacle_quat_wxyz": np.zeros((n, k, 4)),
        }
        for j, obstacle in enumerate(self.obstacles):  # where each was: its pose is a function of time
            if not n:
                continue
            if obstacle.moving:
                poses = [obstacle.pose_at(t)[0] for t in c["time_s"]]
                c["obstacle_position_m"][:, j] = [p.position_m for p in poses]
                c["obstacle_quat_wxyz"][:, j] = [p.quat_wxyz for p in poses]
            else:  # (one pose for every tick)
                c["obstacle_position_m"][:, j] = obstacle.pose.position_m
                c["obstacle_quat_wxyz"][:, j] = obstacle.pose.quat_wxyz
        assert set(c) == set(CHANNELS), set(c) ^ set(CHANNELS)
        return {name: array.astype(CHANNELS[name][1], copy=False) for name, array in c.items()}

    def latest(self) -> dict[str, np.ndarray] | None:
        """The last tick logged, channel by channel, or None before the first."""
        if self.n == 0:
            return None
        return {name: array[0] for name, array in self.channels(self.n - 1, self.n).items()}

    def recording(self, expectations: list[dict], meta: RecordingMeta) -> Recording:
        """The run so far as a `Recording` (its channels the store's arrays: the run is held once)."""
        self._decode_chunk()  # (also when nothing ran: the store learns the channels' shapes)
        return Recording(self._store.join(), list(self.events), list(expectations), meta.to_dict())

"""A run of servo ticks as one compiled call: read the sensors, the servo tick, step the plant, and again.

Between two evaluations of the parameters (every fourth tick at 1 kHz / 250 Hz) a fixed-length run on the
ideal plant has nothing to decide in Python, yet a tick done through Python spends as long in calls (the
readings, the servo's wrapper, `Plant.step`, the log) as in the servo and the physics together. Here those
ticks are one compiled loop: each tick reads the joint angles, rates and the wrist wrench from MuJoCo's data
(as `Plant.q`, `Plant.qd`, `Plant.wrench_on_tool` do), runs the same compiled servo tick
(`servo_kernel_for(n)`) and steps the plant through the plant's own compiled step
(`plant/compiled_step.step_plant`, the same as `Plant.step`). What is computed is unchanged: the tests run
both loops and compare every logged number bit for bit.

`ServoLoop.burst_ready` says when it applies: the ideal plant's readings (a realistic plant's sensor and
actuator models are Python), no disturbance observer, no obstacles or joint-limit potentials computed per
tick in Python, no per-tick hook, and a plant that `Plant.compiled_handles` can step (not the Panda's
smooth friction).
"""

from __future__ import annotations

import hashlib
import types
from functools import lru_cache
from pathlib import Path

import numpy as np
from numba import njit

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.servo_kernel import servo_kernel_for
from cosmos_lang.plant.compiled_step import StepHandles, step_plant

NO_WARNING = -1  # burst_kernel's answer when every tick stepped cleanly
servo_tick = None  # the burst's call of the servo tick: bound per joint count in burst_kernel_for's copy of these globals


def _kernel_sources_stamp() -> int:
    """A hash of the sources of the compiled code the burst links: the control kernels and the plant's step.

    numba's cache of a function is invalidated by its own file only; the burst links the servo tick compiled
    from control/*.py and `step_plant` from plant/compiled_step.py, so a hash of their contents is one of its
    closure's values, which numba's cache key includes: an edited kernel is never run from a stale burst.
    """
    package = Path(__file__).resolve().parents[1]
    sources = sorted((package / "control").glob("*.py")) + [package / "plant" / "compiled_step.py"]
    digest = hashlib.sha256()
    for path in sources:
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return int(digest.hexdigest()[:15], 16)


def _template(n_joints: int, sources_stamp: int):
    """The burst for an arm of `n_joints` (a closure on it: numba's cache keeps one entry per joint count)."""
    n = n_joints
    O_TAU = K.O_TAU

    def servo_burst(first, end, rows, per_tick_rows, compliance, state, obstacle_torque, terms, params, work, log,
                    saturated, qpos, qvel, wrench, model_address, data_address, ctrl, steps, warnings):
        """Ticks first..end-1: log line k into log[k], saturation into saturated[k]; rows[k] (or rows[0]) their
        setpoints. Returns the tick after whose step MuJoCo counted a warning, or NO_WARNING."""
        if sources_stamp < 0:  # never: it makes the stamp a closure value (numba's cache key), see _kernel_sources_stamp
            return first
        q, qd, wrench_raw = np.empty(n), np.empty(n), np.empty(6)
        for k in range(first, end):
            for i in range(n):
                q[i], qd[i] = qpos[i], qvel[i]
            for i in range(6):
                wrench_raw[i] = wrench[i]
            row = rows[k] if per_tick_rows else rows[0]
            out = log[k]
            saturated[k] = servo_tick(q, qd, wrench_raw, row, compliance, state, obstacle_torque, terms, params, out, work)
            if step_plant(model_address, data_address, ctrl, out[O_TAU : O_TAU + n], steps, warnings):
                return k
        return -1

    return servo_burst


@lru_cache(maxsize=None)
def burst_kernel_for(n_joints: int):
    """The compiled burst for `n_joints`, calling that arm's servo tick.

    The servo tick is a global of the burst's code, not a closure variable: numba keys its disk cache on a
    closure's values, and a compiled function among them would make a new key in every process.
    """
    template = _template(n_joints, _kernel_sources_stamp())
    scope = dict(template.__globals__, servo_tick=servo_kernel_for(n_joints))
    function = types.FunctionType(template.__code__, scope, template.__name__, template.__defaults__, template.__closure__)
    function.__qualname__ = template.__qualname__
    return njit(cache=True)(function)


def plant_operands(handles: StepHandles, steps: int) -> tuple:
    """The burst's trailing arguments for the plant behind `handles`, `steps` plant steps per tick (bound once)."""
    h = handles
    return h.qpos, h.qvel, h.wrench, h.model_address, h.data_address, h.ctrl, steps, h.warnings

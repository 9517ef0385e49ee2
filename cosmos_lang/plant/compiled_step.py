"""The plant's step as compiled code: MuJoCo's `mj_step` called from numba, for a servo loop compiled around it.

A servo tick that goes through Python costs more in calls than in arithmetic (the servo kernel, the step and
the readings are each a few microseconds of work behind a few microseconds of call), so a run of ticks with
nothing to decide between them in Python is one compiled call (runtime/servo_burst.py). That call steps the
simulation through `step_plant` below: the plant stays the only code that changes MuJoCo's state, and it does
here exactly what `Plant.step` does (the same control write, the same number of `mj_step` calls, the same
warning counters read after them). An arm with a smooth Coulomb friction model (the Panda) is not stepped here:
numpy's tanh and the compiled one differ in the last bits, and a compiled loop must compute what the Python
one does.

`mj_step` is reached as an external symbol of the MuJoCo library the Python bindings load (made visible to
numba's linker with `llvmlite.binding.load_library_permanently`), its model and data given by their addresses
(`MjModel._address`, `MjData._address`): the compiled code holds no address, so numba caches it on disk.
"""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass

import llvmlite.binding as llvm
import llvmlite.ir as ir
import mujoco
import numba
import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

BAD_CTRL = int(mujoco.mjtWarning.mjWARN_BADCTRL)
BAD_QPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
BAD_QVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
BAD_QACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


def _load_mujoco_symbols() -> bool:
    """Make the bindings' MuJoCo library's symbols visible to numba's linker; False if it cannot be found."""
    found = sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so*")))
    found += sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco*.dylib")))
    if not found:
        return False
    llvm.load_library_permanently(found[0])  # already loaded by the bindings: this only exports its symbols
    return True


# False: Plant.compiled_handles() is None and loops run tick by tick in Python (also under NUMBA_DISABLE_JIT,
# where the intrinsic below cannot run)
AVAILABLE = not numba.config.DISABLE_JIT and _load_mujoco_symbols()


@intrinsic
def _mj_step(typingctx, model_address, data_address):
    """mj_step(const mjModel* m, mjData* d) on the objects at these addresses."""
    sig = types.void(types.int64, types.int64)

    def codegen(context, builder, signature, args):
        pointer = cgutils.voidptr_t
        function = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [pointer, pointer]), "mj_step")
        builder.call(function, [builder.inttoptr(args[0], pointer), builder.inttoptr(args[1], pointer)])
        return context.get_dummy_value()

    return sig, codegen


@dataclass(frozen=True, eq=False)
class StepHandles:
    """What a compiled loop needs to read the arm's sensors and step the plant (`Plant.compiled_handles`).

    The arrays are live views of MuJoCo's data: readers must copy what they keep.
    """

    model_address: int
    data_address: int
    qpos: np.ndarray  # (n,) the arm's joint angles [rad]
    qvel: np.ndarray  # (n,) the arm's joint rates [rad/s]
    wrench: np.ndarray  # (6,) the wrist sensor's force and torque, sensor frame [N, N m] (Plant.wrench_on_tool)
    ctrl: np.ndarray  # (n,) the motors' torque commands [N m]
    warnings: np.ndarray  # MuJoCo's warning counters (mjData.warning.number)


@njit(cache=True)
def step_plant(model_address, data_address, ctrl, tau_Nm, steps, warnings) -> bool:
    """`Plant.step(tau_Nm, steps)` compiled: True if MuJoCo counted a bad control or a diverged state (the caller raises)."""
    for i in range(tau_Nm.shape[0]):
        ctrl[i] = tau_Nm[i]
    for _ in range(steps):
        _mj_step(model_address, data_address)
    return warnings[BAD_CTRL] != 0 or warnings[BAD_QPOS] != 0 or warnings[BAD_QVEL] != 0 or warnings[BAD_QACC] != 0

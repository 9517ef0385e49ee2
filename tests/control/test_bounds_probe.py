"""Proof that a run checks bounds: an out-of-range read raises, in a new kernel and in the servo kernel.

These run only under NUMBA_BOUNDSCHECK=1, in the subprocess of test_bounds_checked_run.py, which
fails if they did not run and pass: the bounds-checked run cannot silently check nothing. The
servo probe tells a kernel compiled in this run from one loaded from a cache made without the
checks: a cached kernel keeps the flags it was compiled with (numba's cache key has no
BOUNDSCHECK), and then reads past the short buffer silently.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from numba import config, njit

from cosmos_lang.control.osc import OperationalSpaceController, setpoint_row
from cosmos_lang.control.servo_kernel import servo_kernel, work_size
from cosmos_lang.setpoints import CartesianSample
from cosmos_lang.setpoints.compliance import Compliance

from .conftest import GOOD

pytestmark = pytest.mark.skipif(os.environ.get("NUMBA_BOUNDSCHECK") != "1", reason="only in the bounds-checked run (NUMBA_BOUNDSCHECK=1)")


def test_numba_reads_the_setting():
    assert config.BOUNDSCHECK == 1


def test_an_index_out_of_range_raises_in_a_new_kernel():
    @njit
    def read(buffer, i):
        return buffer[i]

    with pytest.raises(IndexError):
        read(np.zeros(3), 3)


def test_the_servo_kernel_of_this_run_checks_bounds(arm):
    """A terms buffer cut before the position Hessian (its last block, which the pose estimator reads): the tick
    must raise rather than read past the end."""
    controller = OperationalSpaceController(arm)
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    row = setpoint_row(CartesianSample(T[:3, 3], T[:3, :3], np.zeros(6), np.zeros(6)))
    args = (q, np.zeros(6), controller.static_wrench(terms), row, controller.compliance_row(Compliance.position()), controller.new_state(), np.zeros(6))
    layout, n = controller.layout, arm.dof
    out, work = np.empty(layout.OUT_SIZE), np.empty(work_size(n))
    servo_kernel(*args, terms.packed, controller.kernel_params, out, work)  # whole: fine
    with pytest.raises(IndexError):
        servo_kernel(*args, terms.packed[: layout.T_H].copy(), controller.kernel_params, out, work)

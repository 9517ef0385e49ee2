"""The compiled servo tick against its numpy reference (servo_reference.py), over random ticks.

Tolerance: each block of the log line and of the state agrees within 1e-9 of its own scale
(max(1, |reference|), so N m for torques, m for positions). Both sides evaluate the same
formulas in float64 in a different order (and the force-axes decoupling solves its 6x6 system
by hand in the kernel, by LAPACK here): rounding differs by ~1e-15 relative, times the condition
number of that system, kept below 1e6 here (below 1e5 for 90 % of configurations), and the
Coulomb term's tanh(u / 3 mrad/s) magnifies it near u = 0. Measured: at most 5e-12 over 3000
random ticks. A wrong index, a swapped block or a missing term shows at 1e-6 or far above.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, assume, example, given, settings

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.servo_reference import ServoTerms, Tick, servo_tick
from cosmos_lang.setpoints import TaskSpace
from cosmos_lang.setpoints.compliance import Compliance

from .conftest import forward_dynamics_task_acceleration
from .servo_cases import ARM, Choices, TickInputs, choices, controller, make_tick, run_kernel, seeds

TOLERANCE = 1e-9  # relative to each block's scale; see the module docstring
FORCE_Z = (False, False, True, False, False, False)


def reference(t: TickInputs) -> Tick:
    return servo_tick(t.q, t.qd, t.wrench_raw, t.row, t.compliance, t.state.copy(), t.obstacle_torque, t.terms, t.params)


def well_conditioned(t: TickInputs) -> bool:
    """J A^-1 J^T (the force-axes decoupling's system) is far enough from singular for 1e-9 agreement."""
    terms = ServoTerms.unpack(t.terms, 6, t.n)
    return np.linalg.cond(terms.J @ terms.A_inv @ terms.J.T) < 1e6


def assert_agrees(t: TickInputs) -> None:
    out, state, saturated = run_kernel(t)
    ref = reference(t)
    assert np.all(np.isfinite(out)), "a block of the log line left unwritten or computed from unwritten scratch"
    layout = K.for_joints(t.n)
    got_out, got_state = layout.OUT.unpack(out), layout.STATE.unpack(state)
    for got, want in ((got_out, ref.out), (got_state, ref.state)):
        assert got.keys() == want.keys()
        for name, value in want.items():
            scale = max(1.0, float(np.max(np.abs(value))))
            np.testing.assert_allclose(got[name], value, rtol=0, atol=TOLERANCE * scale, err_msg=name)
    assert saturated == ref.saturated


# Each branch at least once, whatever Hypothesis draws: plain tracking, saturated goal attraction,
# the three task kinds, a force axis held (setpoint re-synchronised), mid-blend, free space
# (force-axes decoupling), a push (external-force decoupling) on compliant axes, fast joints.
@example(c=Choices(), seed=1)
@example(c=Choices(attract=True, saturate=True), seed=2)
@example(c=Choices(task=TaskSpace.POSITION, attract=True), seed=3)
@example(c=Choices(task=TaskSpace.POSITION_AXIS, obstacles=True), seed=4)
@example(c=Choices(force_axes=FORCE_Z, attached=True), seed=5)
@example(c=Choices(force_axes=(True, False, True, False, True, False), mid_blend=True), seed=6)
@example(c=Choices(force_axes=FORCE_Z, compliant=(True, True, False, False, False, False), contact="pushed"), seed=7)
@example(c=Choices(task=TaskSpace.POSITION, compliant=(True,) * 6, contact="pushed", fast=True), seed=8)
@example(c=Choices(force_axes=FORCE_Z, friction=False, decouple=False, fast=True), seed=9)
@example(c=Choices(slew=True), seed=10)
@example(c=Choices(attract=True, slew=True, fast=True), seed=11)
@example(c=Choices(arm="panda"), seed=12)
@example(c=Choices(arm="panda", force_axes=FORCE_Z, compliant=(True, True, False, False, False, False), contact="pushed"), seed=13)
@example(c=Choices(arm="panda", task=TaskSpace.POSITION_AXIS, obstacles=True, slew=True), seed=14)
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(choices, seeds)
def test_the_kernel_tick_agrees_with_the_reference(c, seed):
    t = make_tick(c, seed)
    assume(well_conditioned(t))
    assert_agrees(t)


@pytest.mark.parametrize("seed", range(5))
def test_the_tick_reads_no_scratch_it_has_not_written(seed):
    """The same tick from scratch full of NaN and full of garbage: the same result, to the bit."""
    c = Choices(force_axes=FORCE_Z, compliant=(True, False, False, False, False, False), mid_blend=True, attract=seed % 2 == 1)
    t = make_tick(c, seed)
    nan_out, nan_state, _ = run_kernel(t, np.nan)
    junk_out, junk_state, _ = run_kernel(t, 1e300)
    np.testing.assert_array_equal(nan_out, junk_out)
    np.testing.assert_array_equal(nan_state, junk_state)


def test_the_axis_error_of_opposite_tool_axes_turns_about_a_normal():
    """position_axis with z_d = -z: the cross product vanishes and the error turns pi about the basis's first axis."""
    t = make_tick(Choices(task=TaskSpace.POSITION_AXIS), seed=11)
    terms = ServoTerms.unpack(t.terms, 5)
    row = t.row.copy()
    R_c = terms.R_c
    row[K.R_R : K.R_R + 9] = (R_c @ np.diag([1.0, -1.0, -1.0])).ravel()  # z_d = -z at q = q_c
    t = TickInputs(terms.q_c, t.qd, t.wrench_raw, row, t.compliance, t.state, t.obstacle_torque, t.terms, t.params)
    out, _, _ = run_kernel(t)
    np.testing.assert_allclose(out[K.O_ERR + 3 : K.O_ERR + 6], np.pi * terms.basis[0], atol=1e-12)
    assert_agrees(t)


def test_the_reference_decouples_the_end_effector_like_the_physics():
    """The reference checked on its own (eq. 11): at q = q_c its torque gives x_dd = F* under pinocchio's dynamics."""
    ctl = controller(TaskSpace.POSE, False, True)
    rng = np.random.default_rng(3)
    q = np.radians([30, 60, -150, 20, -40, 10])
    terms = ctl.evaluate_parameters(q)
    qd = rng.normal(size=6) * 0.3
    T = ARM.tool_pose(q)
    row = np.zeros(K.ROW_SIZE)
    row[K.R_P : K.R_P + 3] = T[:3, 3] + [0.01, -0.02, 0.005]
    row[K.R_R : K.R_R + 9] = (pin.exp3(np.array([0.1, -0.2, 0.05])) @ T[:3, :3]).ravel()
    row[K.R_V : K.R_A + 6] = rng.normal(size=12) * 0.1
    crow = ctl.compliance_row(Compliance.position())
    tick = servo_tick(q, qd, ctl.static_wrench(terms), row, crow, ctl.new_state(), np.zeros(6), terms.packed, ctl.kernel_params)
    assert not tick.saturated
    x_dd = forward_dynamics_task_acceleration(ARM, q, qd, tick.out["tau"])
    np.testing.assert_allclose(x_dd, tick.out["F_star"], atol=1e-8)

"""The compliance kernel's functions against compliance_reference.py, and the reference against its laws.

Tolerance 1e-9 of each result's scale (max(1, |reference|)): float64 on both sides, summed in a
different order; the force-axes decoupling's hand-written elimination against LAPACK's solve,
with J A^-1 J^T's condition number kept below 1e6 (rounding ~1e-15 times that).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from cosmos_lang.control import compliance_kernel as CK
from cosmos_lang.control import compliance_reference as ref
from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.servo_reference import ServoTerms
from cosmos_lang.setpoints import TaskSpace

from .conftest import GOOD
from .servo_cases import ARM, controller

DT = 1e-3  # the servo period of every controller here (1 kHz)

TOLERANCE = 1e-9
DIMS = {TaskSpace.POSE: 6, TaskSpace.POSITION: 3, TaskSpace.POSITION_AXIS: 5}
weight_kinds = st.tuples(*[st.sampled_from(["force", "blend", "position"])] * 6)


def close(got, want, name=""):
    scale = max(1.0, float(np.max(np.abs(want))))
    np.testing.assert_allclose(got, want, rtol=0, atol=TOLERANCE * scale, err_msg=name)


def rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def weights_of(kinds, rng) -> np.ndarray:
    return np.array([{"force": 0.0, "position": 1.0}.get(k, rng.uniform(0.0, 1.0)) for k in kinds])


def terms_at(task: TaskSpace, q):
    ctl = controller(task, False, True)
    terms = ctl.evaluate_parameters(q)
    return ctl, terms, ServoTerms.unpack(terms.packed, DIMS[task])


def near_good(rng) -> np.ndarray:
    """A configuration near one of the well-conditioned ones (no singular blend)."""
    return GOOD[rng.integers(len(GOOD))] + rng.uniform(-0.1, 0.1, 6)


def well_conditioned(T: ServoTerms) -> bool:
    return np.linalg.cond(T.J @ T.A_inv @ T.J.T) < 1e6


Z_FORCE = ("position", "position", "force", "position", "position", "position")
MIXED = ("force", "blend", "position", "blend", "position", "force")


# every stage of the free-space gate, whatever Hypothesis draws: fading in, free, wholly free, in contact
@example(TaskSpace.POSE, Z_FORCE, True, 0.05, False, 1)
@example(TaskSpace.POSE, Z_FORCE, True, 0.15, False, 2)
@example(TaskSpace.POSE, MIXED, True, 0.3, False, 3)
@example(TaskSpace.POSE, MIXED, True, 0.3, True, 4)
@settings(max_examples=300, deadline=None)
@given(st.sampled_from(list(TaskSpace)), weight_kinds, st.booleans(), st.sampled_from([0.0, 0.05, 0.15, 0.3]), st.booleans(), st.integers(0, 2**32 - 1))
def test_force_axes_decoupling_agrees_with_the_reference(task, kinds, enabled, free_for_s, pushed, seed):
    """Including the kernel's hand-written Gaussian elimination, against np.linalg.solve."""
    rng = np.random.default_rng(seed)
    ctl, terms, T = terms_at(task, rng.uniform(ARM.q_min, ARM.q_max))
    assume(well_conditioned(T))
    Rc, w = rotation(rng), weights_of(kinds, rng)
    wrench = rng.uniform(-20, 20, 6) if pushed else rng.uniform(-0.3, 0.3, 6)
    Fa = (1.0 - w) * rng.uniform(-20, 20, 6)
    state = np.zeros(ctl.layout.STATE_SIZE)
    state[K.S_FREE] = free_for_s
    out0, expected0 = rng.normal(size=6), rng.normal(size=6)  # the kernel adds to what is there
    out, expected, scratch = out0.copy(), expected0.copy(), np.full(CK.force_axes_scratch_size(ctl.arm.dof), np.nan)
    CK.force_axes_decoupling(wrench, Fa, w, Rc, state, ctl.kernel_params, terms.packed, DIMS[task], enabled, out, expected, scratch,
                             ctl.arm.dof, ctl.layout.T_AINV)
    C, motion, free_after = ref.force_axes_decoupling(wrench, Fa, w, Rc, free_for_s, DT, T.J, T.A_inv, DIMS[task], enabled,
                                                      ctl.kernel_params[K.P_FREE_AFTER])
    close(out - out0, C, "C")
    close(expected - expected0, motion, "expected motion")
    assert state[K.S_FREE] == pytest.approx(free_after, abs=1e-15)


@pytest.mark.parametrize("seed", range(10))
def test_in_free_space_the_position_axes_do_not_move(seed):
    """The law the reference solves: W Lambda^-1 (n + C) = 0 on the position axes (w = 1), frame axes."""
    rng = np.random.default_rng(seed)
    _, _, T = terms_at(TaskSpace.POSE, near_good(rng))
    Rc = rotation(rng)
    w = np.ones(6)
    w[rng.choice(6, size=rng.integers(1, 4), replace=False)] = 0.0
    Fa = (1.0 - w) * rng.uniform(-20, 20, 6)
    wrench = np.zeros(6)  # nothing touches the tool
    C, _, _ = ref.force_axes_decoupling(wrench, Fa, w, Rc, 0.5, DT, T.J, T.A_inv, 6, True, CK.FREE_AFTER_S)
    R6 = ref.six(Rc)
    acceleration_frame = R6.T @ (T.J @ T.A_inv @ T.J.T) @ (R6 @ Fa + C)
    assert np.abs(C).max() > 1e-3  # it acts
    np.testing.assert_allclose(acceleration_frame[w == 1.0], 0.0, atol=1e-9 * np.abs(acceleration_frame).max())
    np.testing.assert_allclose((R6.T @ C)[w == 0.0], 0.0, atol=1e-12)  # nothing along the force axes


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(list(TaskSpace)), weight_kinds, st.tuples(*[st.booleans()] * 6), st.booleans(), st.integers(0, 2**32 - 1))
def test_external_force_decoupling_agrees_with_the_reference(task, kinds, compliant, enabled, seed):
    rng = np.random.default_rng(seed)
    ctl, terms, T = terms_at(task, rng.uniform(ARM.q_min, ARM.q_max))
    Rc, w = rotation(rng), weights_of(kinds, rng)
    wrench = rng.uniform(-20, 20, 6)
    compliance = np.zeros(K.COMPLIANCE_SIZE)
    compliance[K.C_KP : K.C_KP + 6] = np.where(compliant, 0.0, rng.uniform(1, 400, 6))
    out, expected = np.full(6, np.nan), np.full(6, np.nan)
    CK.external_force_decoupling(wrench, w, Rc, compliance, terms.packed, DIMS[task], enabled, out, expected, np.full(CK.EXTERNAL_SIZE, np.nan))
    C, motion = ref.external_force_decoupling(wrench, w, Rc, compliance[K.C_KP : K.C_KP + 6], T.Lambda, enabled)
    close(out, C, "C")
    close(expected, motion, "expected motion")


@pytest.mark.parametrize("seed", range(10))
def test_an_external_push_moves_each_position_axis_alone(seed):
    """The law of the external decoupling: Lambda^-1 (W F_ext + C) = R6 M^-1 W F_ext, M = diag(R6^T Lambda R6)."""
    rng = np.random.default_rng(seed)
    _, _, T = terms_at(TaskSpace.POSE, near_good(rng))
    Rc, w = rotation(rng), (rng.random(6) < 0.7).astype(float)
    wrench = rng.uniform(-20, 20, 6)  # robot on environment: F_ext = -wrench
    C, _ = ref.external_force_decoupling(wrench, w, Rc, np.zeros(6), T.Lambda, True)
    R6 = ref.six(Rc)
    F_ext_frame = -R6.T @ wrench
    M = np.diag(R6.T @ T.Lambda @ R6)
    np.testing.assert_allclose(np.linalg.solve(T.Lambda, R6 @ (w * F_ext_frame) + C), R6 @ (w * F_ext_frame / M), rtol=1e-9, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.booleans(), st.integers(0, 2**32 - 1))
def test_the_sensed_wrench_agrees_with_the_reference(attached, seed):
    rng = np.random.default_rng(seed)
    ctl = controller(TaskSpace.POSE, False, True)
    P = ctl.layout.PARAMS.unpack(ctl.kernel_params)
    p, R = rng.uniform(-0.5, 0.5, 3), rotation(rng)
    frame_p, frame_R = rng.uniform(-0.3, 0.3, 3), rotation(rng)
    origin, Rc = ref.frame_in_world(p, R, frame_p, frame_R, attached)
    compliance = np.zeros(K.COMPLIANCE_SIZE)
    compliance[K.C_P : K.C_P + 3], compliance[K.C_R : K.C_R + 9], compliance[K.C_ATTACHED] = frame_p, frame_R.ravel(), float(attached)
    got_origin, got_Rc = np.empty(3), np.empty((3, 3))
    CK.frame_pose(p, R, compliance, got_origin, got_Rc)
    close(got_origin, origin, "origin")
    close(got_Rc, Rc, "Rc")
    state = np.zeros(ctl.layout.STATE_SIZE)
    state[K.S_BIAS : K.S_BIAS + 6] = bias = rng.uniform(-1, 1, 6)
    raw = rng.uniform(-30, 30, 6)
    frame_out, world_out = np.full(6, np.nan), np.full(6, np.nan)
    CK.sense_wrench(raw, p, R, origin, Rc, state, ctl.kernel_params, frame_out, world_out, np.full(CK.SENSE_SIZE, np.nan))
    tool = ref.ToolWeight(P["tool_mass"], P["tool_com_flange"], P["R_tool_flange"], P["p_tool_flange"], P["gravity"])
    want_frame, want_world = ref.sensed_wrench(raw, bias, p, R, origin, Rc, tool)
    close(frame_out, want_frame, "frame")
    close(world_out, want_world, "world")


@settings(max_examples=300, deadline=None)
@given(st.tuples(*[st.booleans()] * 6), st.booleans(), st.booleans(), st.integers(0, 2**32 - 1))
def test_the_selection_blend_and_force_commands_agree_with_the_reference(force_axes, mid_blend, limit_filter, seed):
    rng = np.random.default_rng(seed)
    ctl = controller(TaskSpace.POSE, False, True, limit_filter=limit_filter)
    params = ctl.kernel_params
    assert params[K.P_DT] == DT
    assert (params[K.P_VLIMALPHA] < 1.0) == limit_filter
    compliance = np.zeros(K.COMPLIANCE_SIZE)
    target = np.where(force_axes, 0.0, 1.0)
    compliance[K.C_SEL : K.C_SEL + 6] = target
    compliance[K.C_FD : K.C_FD + 6] = rng.uniform(-20, 20, 6)
    compliance[K.C_VLIM : K.C_VLIM + 6] = np.where(rng.random(6) < 0.2, 0.0, rng.uniform(0.01, 0.5, 6))
    compliance[K.C_FKP], compliance[K.C_FKI], compliance[K.C_FKV] = rng.uniform(0, 2), rng.uniform(0, 50), rng.uniform(0, 30)
    compliance[K.C_FLIM], compliance[K.C_TSW] = rng.uniform(1, 50), rng.uniform(0.001, 0.2)
    state = np.zeros(ctl.layout.STATE_SIZE)
    state[K.S_SEL : K.S_SEL + 6] = rng.uniform(0, 1, 6) if mid_blend else target
    state[K.S_INT : K.S_INT + 6], state[K.S_FD : K.S_FD + 6] = rng.uniform(-5, 5, 6), rng.uniform(-10, 10, 6)
    state[K.S_CONTACT : K.S_CONTACT + 6] = rng.choice([0.0, CK.HELD_SHORT_S - DT / 2, 1.0], 6)
    state[K.S_VLIM : K.S_VLIM + 6] = rng.uniform(-0.6, 0.6, 6)
    before = ctl.layout.STATE.unpack(state)
    v, F_motion = rng.uniform(-0.6, 0.6, 6), rng.uniform(-50, 50, 6)
    sensed = compliance[K.C_FD : K.C_FD + 6] + rng.uniform(-8, 8, 6)  # within the integration band or not
    weights = np.full(6, np.nan)
    CK.update_selection(compliance, state, params, weights)
    F_star, Fa = F_motion.copy(), np.full(6, np.nan)
    CK.force_commands(v, sensed, weights, compliance, state, params, F_star, Fa)

    C = K.COMPLIANCE.unpack(compliance)
    blend, w = ref.blend_selection(before["selection_blend"], target, DT, C["switch_time"])
    loop = ref.ForceLoop(C["force_kp"], C["force_ki"], C["force_kv"], C["pi_limit"], float(params[K.P_VLIMGAIN]), DT,
                         float(params[K.P_VLIMALPHA]))
    want = ref.force_commands(v, sensed, w, F_motion, target, C["wrench_d"], before["wrench_d_in_effect"], before["force_integral"], C["velocity_limit"], loop,
                              before["in_contact_for_s"], before["limit_velocity"])
    after = ctl.layout.STATE.unpack(state)
    close(after["selection_blend"], blend, "blend")
    close(weights, w, "weights")
    got_all = (F_star, Fa, after["wrench_d_in_effect"], after["force_integral"], after["in_contact_for_s"], after["limit_velocity"])
    assert len(got_all) == len(want)
    for got, expected, name in zip(got_all, want, ("F*", "Fa", "F_d", "I", "held short", "limit velocity")):
        close(got, expected, name)


def test_a_force_held_short_in_contact_is_integrated_after_a_while_and_one_in_free_space_never():
    """10 N asked along z. Touching at 3.3 N (a stiction-held arm, realistic plant): far from the goal, the integral
    holds for the first HELD_SHORT_S in contact (the rise of a press, which it would wind up), then grows at ki times
    the error however far. Sensing nothing (the approach), or pulled the other way, it never does."""
    loop = ref.ForceLoop(kp=1.0, ki=30.0, kv=20.0, pi_limit=50.0, velocity_limit_gain=100.0, dt=DT)
    w = np.array([1, 1, 0, 1, 1, 1.0])
    wrench_d = np.array([0, 0, 10.0, 0, 0, 0])
    velocity_limit = np.full(6, 0.02)
    almost = CK.HELD_SHORT_S - DT / 2
    for sensed_z, in_contact_s, grows in ((3.3, 0.0, False), (3.3, almost, True), (0.0, almost, False), (-3.3, almost, False)):
        sensed = np.array([0, 0, sensed_z, 0, 0, 0])
        contact = np.zeros(6)
        contact[2] = in_contact_s
        _, _, _, integral, contact_after, _ = ref.force_commands(
            np.zeros(6), sensed, w, np.zeros(6), w, wrench_d, wrench_d, np.zeros(6), velocity_limit, loop, contact
        )
        assert integral[2] == pytest.approx(30.0 * (10.0 - sensed_z) * DT if grows else 0.0, rel=1e-12), (sensed_z, in_contact_s)
        assert contact_after[2] == pytest.approx(in_contact_s + DT if sensed_z > 1.0 else max(0.0, in_contact_s - DT), rel=1e-12)


def test_a_force_axis_standing_on_a_surface_past_its_impact_is_not_braked_by_its_velocity_limit():
    """Beyond its 20 mm/s limit a force axis is braked at velocity_limit_gain, except while it is touching after
    HELD_SHORT_S in contact (it cannot run away: the surface holds it; what the rates show is the encoders' counts);
    it is braked again at the first tick it senses nothing, and through the impact itself."""
    loop = ref.ForceLoop(kp=1.0, ki=30.0, kv=20.0, pi_limit=50.0, velocity_limit_gain=400.0, dt=DT)
    w = np.array([1, 1, 0, 1, 1, 1.0])
    wrench_d = np.array([0, 0, 10.0, 0, 0, 0])
    v = np.array([0, 0, 0.05, 0, 0, 0])  # 30 mm/s over the limit
    for sensed_z, in_contact_s, braked in ((10.0, 1.0, False), (10.0, 0.05, True), (0.0, 1.0, True), (-3.0, 1.0, True)):
        contact = np.zeros(6)
        contact[2] = in_contact_s
        F_star, *_ = ref.force_commands(v, np.array([0, 0, sensed_z, 0, 0, 0]), w, np.zeros(6), w, wrench_d, wrench_d,
                                        np.zeros(6), np.full(6, 0.02), loop, contact)
        assert F_star[2] == pytest.approx(-20.0 * 0.05 - (400.0 * 0.03 if braked else 0.0), rel=1e-12), (sensed_z, in_contact_s)


def test_a_filtered_velocity_limit_lets_one_encoder_count_pass_and_brakes_a_run_away():
    """One count of 1e-4 rad at the shoulder (0.65 m lever) is a one-tick rate step of 65 mm/s at the tool: raw, it
    is 45 mm/s over a 20 mm/s limit; through 10 Hz (alpha = 1 - exp(-2 pi 10 dt)) it is seen as alpha times it,
    under the limit. A steady 50 mm/s is seen at 50 mm/s within 0.1 s (1 - e^-6.3 of it) and braked."""
    alpha = 1.0 - np.exp(-2.0 * np.pi * 10.0 * DT)
    loop = ref.ForceLoop(kp=1.0, ki=30.0, kv=20.0, pi_limit=50.0, velocity_limit_gain=400.0, dt=DT, velocity_limit_alpha=alpha)
    w = np.array([1, 1, 0, 1, 1, 1.0])
    wrench_d = np.array([0, 0, 10.0, 0, 0, 0])
    limit = np.full(6, 0.02)

    def tick(v_z, seen):
        F_star, *_, seen = ref.force_commands(np.array([0, 0, v_z, 0, 0, 0]), np.zeros(6), w, np.zeros(6), w, wrench_d,
                                              wrench_d, np.zeros(6), limit, loop, np.zeros(6), seen)
        return F_star[2], seen

    F_z, seen = tick(0.065, np.zeros(6))
    assert seen[2] == pytest.approx(alpha * 0.065, rel=1e-12) and seen[2] < 0.02
    assert F_z == pytest.approx(-20.0 * 0.065, rel=1e-12)  # damping only
    seen = np.zeros(6)
    for _ in range(100):
        F_z, seen = tick(0.05, seen)
    assert seen[2] == pytest.approx(0.05 * (1.0 - (1.0 - alpha) ** 100), rel=1e-12)
    assert F_z == pytest.approx(-20.0 * 0.05 - 400.0 * (seen[2] - 0.02), rel=1e-12)

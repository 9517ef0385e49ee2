"""Friction and weight fits (robot/identified.py) against lines and models built here with known answers."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.robot.identified import (JointFriction, fit_friction, fit_gravity, gravity_parameters, gravity_regressor,
                                          identified_params)
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.robot.puma560 import Puma560

PARAMS = load_arm_params()
NOMINAL = Puma560("peg", PARAMS)


def random_q(rng, n=1):
    return rng.uniform(NOMINAL.q_min + 0.2, NOMINAL.q_max - 0.2, (n, NOMINAL.dof))


def test_friction_lines_are_recovered_exactly_and_a_falling_line_is_all_coulomb():
    tc, b = np.array([20.0, 8.0, 6.0, 1.0, 0.8, 0.5]), np.array([6.0, 10.0, 5.0, 0.4, 0.4, 0.2])
    rates = np.array([[0.1] * 6, [0.1] * 6, [0.3] * 6])
    fit = fit_friction(rates, tc + b * rates)
    np.testing.assert_allclose(fit.coulomb_Nm, tc, rtol=1e-12)
    np.testing.assert_allclose(fit.viscous_Nms, b, rtol=1e-12)
    falling = fit_friction(np.array([[0.1], [0.3]]), np.array([[2.0], [1.9]]))
    assert falling.viscous_Nms == (0.0,) and falling.coulomb_Nm == pytest.approx((1.95,), rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_regressor_times_the_parameters_is_pinocchios_gravity(seed):
    q = random_q(np.random.default_rng(seed))[0]
    Y = gravity_regressor(NOMINAL.model, NOMINAL.model.createData(), q)
    np.testing.assert_allclose(Y @ gravity_parameters(NOMINAL.model), NOMINAL.gravity(q), atol=1e-9)


def heavier_arm():
    """Links 2 and 3 8 % heavier with their centres moved 8 mm, and 0.3 kg more on the last link (a payload)."""
    links = list(PARAMS.links)
    for i in (1, 2):
        links[i] = replace(links[i], mass_kg=links[i].mass_kg * 1.08, com_m=tuple(c + 0.008 for c in links[i].com_m))
    links[5] = replace(links[5], mass_kg=links[5].mass_kg + 0.3, com_m=(0.0, 0.01, 0.05))
    return Puma560("peg", replace(PARAMS, links=tuple(links)))


def test_the_gravity_fit_makes_the_model_weigh_what_the_arm_weighs_away_from_the_poses_it_saw():
    """Measured at 12 poses, the identified model's gravity torque at 50 others is within 0.02 N m of the arm's (the
    drawing's is off by up to some N m there); the measurements are the other arm's exact gravity torques."""
    truth, rng = heavier_arm(), np.random.default_rng(3)
    data = NOMINAL.model.createData()
    seen, unseen = random_q(rng, 12), random_q(rng, 50)
    Y = np.array([gravity_regressor(NOMINAL.model, data, q) for q in seen])
    change = fit_gravity(NOMINAL.model, Y, np.array([truth.gravity(q) for q in seen]))
    model = Puma560("peg", identified_params(PARAMS, None, change))
    before = max(np.abs(NOMINAL.gravity(q) - truth.gravity(q)).max() for q in unseen)
    after = max(np.abs(model.gravity(q) - truth.gravity(q)).max() for q in unseen)
    assert before > 1.0 and after < 0.02, (before, after)


def test_identified_friction_lands_at_the_joints_and_keeps_the_directions_ratio():
    friction = JointFriction(coulomb_Nm=(20.0, 8.0, 6.0, 1.0, 0.8, 0.5), viscous_Nms=(6.0, 10.0, 5.0, 0.4, 0.4, 0.2))
    params = identified_params(PARAMS, friction, None)
    for old, new, tc, b in zip(PARAMS.links, params.links, friction.coulomb_Nm, friction.viscous_Nms):
        assert new.coulomb_Nm == pytest.approx(tc, rel=1e-12) and new.viscous_Nms == pytest.approx(b, rel=1e-12)
        assert new.coulomb_motor_Nm[0] / new.coulomb_motor_Nm[1] == pytest.approx(old.coulomb_motor_Nm[0] / old.coulomb_motor_Nm[1])
        assert (new.mass_kg, new.com_m) == (old.mass_kg, old.com_m)

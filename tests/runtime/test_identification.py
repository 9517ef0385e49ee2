"""The calibration session (runtime/identification.py) on plants whose truth only the test reads."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import realise
from cosmos_lang.plant.plant_spec import load_plant_spec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.runtime.identification import identified

PARAMS = load_arm_params()
TOOL = PARAMS.tool("peg")
REALISTIC = load_plant_spec("realistic")


def true_arm(spec, seed):
    """(the plant's varied params, a MuJoCo model of it): what the controller is never given."""
    scene, _ = realise(Scene(params=PARAMS, tool=TOOL, objects=()), spec, seed)
    return scene.params, Plant(scene).model


def true_gravity(model, q):
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    return data.qfrc_bias.copy()  # at rest: the weight alone


@pytest.mark.parametrize("seed", [1, 2])
def test_on_the_realistic_arm_friction_comes_within_5_percent_and_the_weight_within_a_tenth_of_a_newton_metre(seed):
    """The realistic preset draws Coulomb friction x U(0.7, 1.3) per joint, masses and inertias x U(0.9, 1.1), centres of
    mass within 10 mm, a payload to 0.3 kg; the controller sees encoder counts and estimated rates, acts a tick late.
    Identified: every joint's Coulomb friction within 5 % of the arm's; at 20 poses it did not visit (but in the same
    region), the model's weight torques within 0.15 N m of the arm's where the drawing's are off by some N m."""
    truth, model = true_arm(REALISTIC, seed)
    calibration = identified(PARAMS, TOOL, REALISTIC, seed)
    tc_true = np.array([link.coulomb_Nm for link in truth.links])
    np.testing.assert_allclose(calibration.friction.coulomb_Nm, tc_true, rtol=0.05)
    assert calibration.gravity_rms_after_Nm < 0.2 * calibration.gravity_rms_before_Nm
    nominal, identified_arm = Puma560(TOOL, PARAMS), Puma560(TOOL, calibration.params(PARAMS))
    rng = np.random.default_rng(seed)
    centre = np.array(PARAMS.calibration_poses_rad).mean(axis=0)
    errors_before, errors_after = [], []
    for _ in range(20):
        q = centre + rng.uniform(-0.4, 0.4, 6)
        g = true_gravity(model, q)
        errors_before.append(np.abs(nominal.gravity(q) - g).max())
        errors_after.append(np.abs(identified_arm.gravity(q) - g).max())
    assert max(errors_before) > 1.0 and max(errors_after) < 0.15, (max(errors_before), max(errors_after))


def test_on_the_ideal_arm_the_calibration_gives_back_the_drawing():
    """On the model's own arm, sensed exactly, the identified friction is the parameter file's within 2 % and the
    weight within 0.02 N m (rms at the poses): the method adds no error of its own."""
    ideal = load_plant_spec("ideal")
    calibration = identified(PARAMS, TOOL, ideal, 0)
    np.testing.assert_allclose(calibration.friction.coulomb_Nm, [link.coulomb_Nm for link in PARAMS.links], rtol=0.02)
    assert calibration.gravity_rms_before_Nm < 0.02 and calibration.gravity_rms_after_Nm < 0.02


def test_the_calibration_poses_are_the_parameter_files():
    """sim/puma560.toml's [calibration] poses_deg (the poses this module held before they moved to the file)."""
    np.testing.assert_allclose(np.degrees(PARAMS.calibration_poses_rad)[0], [0, 45, -160, 0, 45, 0], atol=1e-12)
    assert len(PARAMS.calibration_poses_rad) == 5


def test_an_arm_without_calibration_poses_is_refused_with_a_hint():
    from dataclasses import replace

    from cosmos_lang.errors import ModelError

    with pytest.raises(ModelError, match="has no calibration poses") as caught:
        identified(replace(PARAMS, calibration_poses_rad=()), TOOL, REALISTIC, 1)
    assert "--model nominal" in caught.value.hint

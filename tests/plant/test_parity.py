"""The parity check: the built-in arms' plant and model agree; a model that reads the arm differently is refused."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.plant import Scene
from cosmos_lang.plant.parity import ParityTolerance, parity_of, require_parity
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.params import built_in_params_path, load_arm_params


@pytest.mark.parametrize("robot, tool", [("puma560", "peg"), ("panda", "hand"), ("panda", "none")])
def test_the_built_in_arms_agree_to_rounding(robot, tool):
    params = load_arm_params(built_in_params_path(robot))
    report = require_parity(parity_of(Scene(params=params, tool=tool), Arm(tool, params)))
    assert report.ok and report.samples == 20
    assert all(d.value < 1e-12 for d in report.disagreements), report.summary()  # one file, two builders: rounding


def test_a_model_with_its_root_placement_dropped_is_refused():
    """pinocchio#2782's failure, made here: the model's first joint placed without the root body's turn."""
    params = load_arm_params(built_in_params_path("panda"))
    arm = Arm("none", params)
    turn = pin.SE3(pin.utils.rotate("z", np.radians(30.0)), np.zeros(3))
    arm.model.jointPlacements[1] = turn * arm.model.jointPlacements[1]
    arm.data = arm.model.createData()
    report = parity_of(Scene(params=params, tool="none"), arm)
    assert not report.ok and report.worst.quantity in ("tool position [m]", "tool rotation [rad]", "tool Jacobian")
    with pytest.raises(ModelError, match="disagree: tool"):
        require_parity(report)


def test_a_wrong_mass_shows_in_the_mass_matrix_and_the_bias(tmp_path):
    text = built_in_params_path("panda").read_text()
    heavier = tmp_path / "panda_heavier.toml"
    heavier.write_text(text.replace("mass_kg = 3.587895", "mass_kg = 3.7", 1))  # link 4 3 % heavier in the model only
    report = parity_of(Scene(params=load_arm_params(built_in_params_path("panda")), tool="none"),
                       Arm("none", load_arm_params(heavier)))
    by_name = {d.quantity: d for d in report.disagreements}
    assert by_name["tool position [m]"].ok and by_name["tool Jacobian"].ok  # kinematics untouched
    assert not by_name["mass matrix (relative)"].ok and not by_name["bias torque (relative)"].ok
    assert by_name["bias torque (relative)"].value > 1e-3


def test_the_tolerance_decides(tmp_path):
    text = built_in_params_path("panda").read_text()
    longer = tmp_path / "panda_longer.toml"
    longer.write_text(text.replace("d_m = 0.384", "d_m = 0.385", 1))  # the forearm 1 mm longer in the model
    scene, arm = Scene(params=load_arm_params(built_in_params_path("panda")), tool="none"), Arm("none", load_arm_params(longer))
    report = parity_of(scene, arm)
    assert not report.ok and 0.5e-3 < {d.quantity: d for d in report.disagreements}["tool position [m]"].value <= 1.0e-3 + 1e-12
    loose = ParityTolerance(position_m=2e-3, rotation_rad=1e-2, jacobian=1e-2, mass_matrix_relative=1e-1, bias_relative=1e-1)
    assert parity_of(scene, arm, tolerance=loose).ok

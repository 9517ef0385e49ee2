"""The parameter file: the published table, the two fixes, and errors for broken files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.robot.params import built_in_params_path, default_params_path, load_arm_params

# Armstrong, Khatib and Burdick 1986 via Corke's Puma560: Jm, G, B, Tc+, Tc- per joint.
MOTOR_TABLE = [
    (200e-6, -62.6111, 1.48e-3, 0.395, -0.435),
    (200e-6, 107.815, 0.817e-3, 0.126, -0.071),
    (200e-6, -53.7063, 1.38e-3, 0.132, -0.105),
    (33e-6, 76.0364, 71.2e-6, 11.2e-3, -16.9e-3),
    (33e-6, 71.923, 82.6e-6, 9.26e-3, -14.5e-3),
    (33e-6, 76.686, 36.7e-6, 3.96e-3, -10.5e-3),
]


@pytest.fixture(scope="module")
def params():
    return load_arm_params()


def test_the_two_unrealisable_entries_are_fixed_as_documented(params):
    link1, link3 = params.links[0], params.links[2]
    assert link1.mass_kg == 1e-6 and link1.com_m == (0.0, 0.0, 0.0)
    assert link1.inertia_kgm2 == (0.175, 0.35, 0.175)
    assert link3.inertia_kgm2 == (0.066, 0.086, 0.020)


@pytest.mark.parametrize("joint", range(6))
def test_joint_side_rotor_inertia_and_friction_follow_from_the_motor_table(params, joint):
    Jm, G, B, tc_pos, tc_neg = MOTOR_TABLE[joint]
    link = params.links[joint]
    assert link.armature_kgm2 == pytest.approx(Jm * G**2, rel=1e-12)
    assert link.viscous_Nms == pytest.approx(B * G**2, rel=1e-12)
    assert link.coulomb_Nm == pytest.approx(0.5 * (abs(tc_pos) + abs(tc_neg)) * abs(G), rel=1e-12)


def test_named_configurations(params):
    deg = {name: np.degrees(params.configuration(name)) for name in ("qz", "qr", "qs", "qn")}
    np.testing.assert_allclose(deg["qz"], 0)
    np.testing.assert_allclose(deg["qr"], [0, 90, -90, 0, 0, 0])
    np.testing.assert_allclose(deg["qs"], [0, 0, -90, 0, 0, 0])
    np.testing.assert_allclose(deg["qn"], [0, 45, -180, 0, 45, 0])


def test_every_link_has_collision_shapes_and_tools_have_mass(params):
    assert all(link.shapes for link in params.links)
    assert params.tools["none"].mass_properties()[0] == 0.0
    assert params.tools["peg"].mass_properties()[0] == pytest.approx(0.2)
    assert params.tools["probe"].mass_properties()[0] == pytest.approx(0.12)


def broken_copy(tmp_path: Path, old: str, new: str, source: Path | None = None) -> Path:
    """A copy of `source` (default: the PUMA's file) with the first `old` replaced by `new`."""
    source = source or default_params_path()
    text = source.read_text()
    assert old in text, f"test set-up: {old!r} not in {source.name}"
    path = tmp_path / source.name
    path.write_text(text.replace(old, new, 1))
    return path


def assert_refused_naming_file_and_key(path: Path, expected: str) -> None:
    with pytest.raises(ModelError) as info:
        load_arm_params(path)
    message = str(info.value)
    assert message.startswith(str(path)), message
    assert re.search(expected, message), message


@pytest.mark.parametrize(
    "old, new, expected",
    [
        ("inertia_kgm2 = [0.066, 0.086, 0.020]", "inertia_kgm2 = [0.066, 0.086, 0.0125]", r"link\[3\]\.inertia_kgm2: .*triangle inequality"),
        ("mass_kg = 17.4", "mass_kg = 0", r"link\[2\]\.mass_kg: must be > 0"),
        ("d_m = 0.67183", "", r"link\[1\]: missing key 'd_m'"),
        ("torque_limit_Nm = 97.6", 'torque_limit_Nm = "a lot"', r"link\[1\]\.torque_limit_Nm: expected a finite number"),
        ("com_m = [-0.3638, 0.006, 0.2275]", "com_m = [-0.3638, 0.006]", r"link\[2\]\.com_m: expected a list of 3"),
        ("qn = [0.0, 45.0, -180.0, 0.0, 45.0, 0.0]", "qn = [0.0, 45.0, -230.0, 0.0, 45.0, 0.0]", r"configurations_deg\.qn: link3 angle -230\.000 deg is outside"),
        ('integrator = "implicitfast"', 'integrator = "leapfrog"', r"plant\.integrator: unknown integrator 'leapfrog'"),
        ('kind = "cylinder"', 'kind = "torus"', r"tools\.peg\.parts\[1\]\.kind: unknown shape kind 'torus'"),
        ("name = \"PUMA 560\"", "name = PUMA 560", r"not valid TOML: .*line \d+"),
    ],
)
def test_a_broken_parameter_file_names_the_file_and_the_key(tmp_path, old, new, expected):
    assert_refused_naming_file_and_key(broken_copy(tmp_path, old, new), expected)


def test_missing_file_is_a_model_error(tmp_path):
    with pytest.raises(ModelError, match="cannot read the file"):
        load_arm_params(tmp_path / "nowhere.toml")


def test_unknown_tool_and_configuration_list_the_known_ones(params):
    with pytest.raises(ModelError, match="peg, probe"):
        params.tool("gripper")
    with pytest.raises(ModelError, match="qz, qr, qs, qn"):
        params.configuration("home")


@pytest.mark.parametrize(
    "old, new, expected",
    [
        # a full tensor whose principal moments break the triangle inequality (xx + yy < zz)
        ("inertia_kgm2 = [0.70337, 0.70661, 0.009117,", "inertia_kgm2 = [0.1, 0.1, 0.5,", r"link\[1\]\.inertia_kgm2: .*triangle inequality"),
        ("inertia_kgm2 = [0.70337, 0.70661, 0.009117,", "inertia_kgm2 = [0.70337, 0.70661, -0.1,", r"link\[1\]\.inertia_kgm2: principal moments of inertia must be > 0"),
        ("q_limits_rad = [-1.7628, 1.7628]", "q_limits_rad = [1.7628, -1.7628]", r"link\[2\]\.q_limits_rad: the lower limit"),
        ("coulomb_Nm = 0.273075", "coulomb_motor_Nm = [0.3, -0.3]", r"link\[1\]\.coulomb_motor_Nm: .*needs the gear_ratio"),
        ("coulomb_Nm = 0.273075", "coulomb_Nm = -1", r"link\[1\]\.coulomb_Nm: must be >= 0"),
        ('\ndh_convention = "modified"', '\ndh_convention = "craig"', r"dh_convention: unknown DH convention 'craig'"),
        ("tool_point_quat_wxyz = [0.9238795325112867, 0.0, 0.0, -0.3826834323650898]", "tool_point_quat_wxyz = [0, 0, 0, 0]",
         r"tools\.hand\.tool_point_quat_wxyz: the quaternion .* has no direction"),
        ("coulomb_smoothing_rad_s = 0.39077", "coulomb_smoothing_rad_s = 0", r"link\[1\]\.coulomb_smoothing_rad_s: must be > 0"),
        ("kv_1_s = 120.0", "kv_1_s = -1", r"force_loop\.kv_1_s: must be >= 0"),
        ("  [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0],\n  [30.0", "  [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 200.0],\n  [30.0",
         r"calibration\.poses_deg: link7 angle 200\.000 deg of a calibration pose is outside its limits"),
        ("  [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0],\n  [30.0", "  [0.0, -45.0, 0.0],\n  [30.0",
         r"calibration\.poses_deg: poses_deg must be a list of configurations of 7 angles each"),
    ],
)
def test_a_broken_panda_file_names_the_file_and_the_key(tmp_path, old, new, expected):
    assert_refused_naming_file_and_key(broken_copy(tmp_path, old, new, built_in_params_path("panda")), expected)


def test_the_pandas_friction_force_loop_and_calibration_come_from_its_file():
    """Gaz et al.'s 2 / phi2 per joint, the Panda's own force loop, five calibration poses; the PUMA has neither of the
    first two (dry friction, the default force loop)."""
    panda = load_arm_params(built_in_params_path("panda"))
    assert panda.links[0].coulomb_smoothing_rad_s == pytest.approx(2.0 / 5.1181, rel=1e-4)
    assert panda.force_loop == (0.5, 30.0, 120.0) and len(panda.calibration_poses_rad) == 5
    puma = load_arm_params()
    assert all(link.coulomb_smoothing_rad_s is None for link in puma.links) and puma.force_loop is None

"""`cosmos info`: link 1's placeholder mass is explained where it is shown."""

from __future__ import annotations

from pathlib import Path

import pytest

from cosmos_lang.cli.main import main
from cosmos_lang.resources import sim_file

DATA = Path(__file__).resolve().parents[1] / "robot" / "data"


def test_link_1s_placeholder_mass_is_marked_and_explained(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.strip("│ ").startswith("1 "))
    assert "1e-06 *" in row
    footnote = out[out.index("* link 1:"):]
    assert "placeholder for no mass" in footnote and "joint-1 axis" in " ".join(footnote.split())


def test_a_real_mass_has_no_footnote(tmp_path, capsys):
    text = sim_file("puma560.toml").read_text()
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(text.replace("mass_kg = 1e-6", "mass_kg = 5.0", 1))
    assert main(["info", "--params", str(heavy)]) == 0
    out = capsys.readouterr().out
    assert "placeholder" not in out and "*" not in out.split("Named configurations")[0]


def test_the_panda_by_name_shows_its_seven_joints_rate_limits_and_the_hand(capsys):
    assert main(["info", "--robot", "panda", "--tool", "hand"]) == 0
    out = capsys.readouterr().out
    assert "Franka Emika Panda  (7 revolute joints, modified DH)" in out
    assert "rate limit [deg/s]" in out and "124.618" in out  # 2.175 rad/s
    row7 = next(line for line in out.splitlines() if line.strip("│ ").startswith("7 "))
    assert "166.003" in row7 and "12" in row7
    assert "turned -45 deg about z" in out and "placeholder" not in out


def test_robot_and_params_exclude_each_other(capsys, tmp_path):
    try:
        main(["info", "--robot", "panda", "--params", str(tmp_path / "x.toml")])
    except SystemExit as stop:
        assert stop.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_parity_compares_the_plant_and_the_model(capsys):
    assert main(["info", "--robot", "panda", "--tool", "hand", "--parity"]) == 0
    line = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("parity"))
    assert "plant and model agree at 20 random configurations" in line and "mass matrix (relative)" in line


@pytest.mark.parametrize("description", ["arm4.urdf", "arm4.xml"])
def test_a_users_description_is_shown_and_its_two_readings_compared(description, capsys):
    """A URDF or MJCF arm (tests/robot/data, with its sidecar): pinocchio's reading is shown, MuJoCo's is compared
    with it (--parity), and `cosmos hold` holds it on the plant MuJoCo built."""
    path = str(DATA / description)
    assert main(["info", "--params", path, "--parity"]) == 0
    out = capsys.readouterr().out
    assert "4 revolute joints" in out and "plant and model agree" in out
    assert main(["hold", "qdown", "--params", path, "--seconds", "0.2"]) == 0
    assert "held qdown for 0.2 s" in capsys.readouterr().out


def test_a_missing_description_is_a_one_line_error(capsys, tmp_path):
    assert main(["info", "--params", str(tmp_path / "arm.urdf")]) == 2
    err = capsys.readouterr().err
    assert "no arm's file" in err and "Traceback" not in err

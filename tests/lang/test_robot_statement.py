"""`robot NAME` / `robot "FILE"`: the program's arm, and the checks that follow from it (docs/language.md)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from cosmos_lang import compile_file, compile_source
from cosmos_lang.lang.source import CompileError

from .test_files import errors as _errors
from cosmos_lang.resources import sim_file
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotSource, built_in

DOWN = "trans(500 mm, 0 mm, 400 mm) * rotx(180 deg)"  # the Panda's tool pointing down, in front of it


def test_a_program_without_the_statement_is_for_the_puma(compile_ok):
    plan = compile_ok("wait 1 s")
    assert plan.robot == DEFAULT_ROBOT and len(plan.start_q_rad) == 6


def test_robot_panda_compiles_for_seven_joints(compile_ok):
    plan = compile_ok(f"robot panda\ntool peg\nmove to {DOWN} speed 0.2 m/s\nmove joints to joints(0 deg, -30 deg, 0 deg, -120 deg, 0 deg, 90 deg, 45 deg)")
    assert plan.robot == built_in("panda") and plan.robot.source is RobotSource.BUILT_IN
    np.testing.assert_allclose(np.degrees(plan.start_q_rad), [0, -45, 0, -135, 0, 90, 45], atol=1e-9)  # its qdown
    assert len(plan.instructions[-1].target.q_rad) == 7


def test_joints_takes_one_angle_per_joint_of_the_arm(error_of):
    error = error_of("robot panda\nmove joints to joints(0 deg, 0 deg, 0 deg, -90 deg, 0 deg, 90 deg)")
    assert "joints() takes 7 arguments (one angle per joint of the arm), got 6" in error.message


def test_an_unknown_robot_names_the_built_in_ones(error_of):
    error = error_of("robot pandaa\nwait 1 s")
    assert error.message == "unknown robot 'pandaa'" and (error.span.line, error.span.column) == (1, 1)
    assert "puma560, panda" in error.hint and "docs/robots.md" in error.hint


def test_robot_must_be_the_first_statement(error_of):
    error = error_of("wait 1 s\nrobot panda")
    assert error.message == "`robot` must be the program's first statement" and error.span.line == 2


def test_robot_is_not_for_an_included_file(tmp_path):
    (tmp_path / "arm.cos").write_text("robot panda\n")
    (tmp_path / "main.cos").write_text('include "arm.cos"\nwait 1 s\n')
    [error] = _errors(tmp_path / "main.cos")
    assert "not in an included file" in error.message and error.span.filename.endswith("arm.cos")


def test_a_parameter_file_in_the_programs_folder(tmp_path):
    shutil.copy(sim_file("panda.toml"), tmp_path / "my_panda.toml")
    (tmp_path / "p.cos").write_text(f'robot "my_panda.toml"\nmove to {DOWN} speed 0.2 m/s\n')
    plan = compile_file(tmp_path / "p.cos")
    assert plan.robot.source is RobotSource.PARAMETER_FILE and plan.robot.name == "my_panda.toml"
    assert plan.robot.path == str((tmp_path / "my_panda.toml").resolve())


@pytest.mark.parametrize("written, expected", [
    ('"../outside.toml"', "'../outside.toml' is outside the program's folder"),
    ('"missing.urdf"', "cannot read 'missing.urdf': no such file"),
    ('"arm.stl"', "'arm.stl' is not an arm COSMOS can load: 'arm.stl' is not an arm's file"),
    ('"broken.toml"', "'broken.toml' is not an arm COSMOS can load"),
])
def test_a_robot_file_that_cannot_be_used(tmp_path, written, expected):
    (tmp_path / "arm.stl").write_text("solid\n")
    (tmp_path / "broken.toml").write_text('name = "half an arm"\n')
    (tmp_path / "p.cos").write_text(f"robot {written}\nwait 1 s\n")
    [error] = _errors(tmp_path / "p.cos")
    assert error.message.startswith(expected) and error.span.line == 1


def test_a_program_without_a_file_cannot_name_a_robot_file():
    with pytest.raises(CompileError, match="no folder to read an arm's file from"):
        compile_source('robot "arm.urdf"\nwait 1 s\n')


def test_the_panda_reach_message_names_it(error_of):
    error = error_of("robot panda\nmove to trans(1500 mm, 0 mm, 400 mm) * rotx(180 deg) speed 0.2 m/s")
    assert error.message.startswith("the Franka Emika Panda cannot reach the target (1500, 0, 400) mm: the tool point "
                                    "would be 1.50 m from the shoulder")


def test_a_turn_past_the_last_joints_limit_is_refused(error_of):
    """About the tool's own axis only joint 7 turns the hand: 170 deg from qdown's 45 deg needs 215 > 166 deg."""
    error = error_of(f"robot panda\ntool peg\nmove to {DOWN} speed 0.2 m/s\nmove by rotz(170 deg) in tool speed 0.2 m/s")
    assert error.message.startswith("the path turns joint 7 past its limit of 166 deg") and error.span.line == 4


def test_a_turn_the_redundancy_can_take_is_accepted(compile_ok):
    compile_ok(f"robot panda\ntool peg\nmove to {DOWN} speed 0.2 m/s\nmove by rotz(90 deg) in tool speed 0.2 m/s")

"""The compiler: statements -> plan instructions; static unrolling, run-time branches, procedures, includes."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang import compile_file
from cosmos_lang.lang import plan
from cosmos_lang.lang.source import CompileError

A = "trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)"
B = "trans(550 mm, 0 mm, 300 mm) * rotx(180 deg)"


def kinds(p) -> list[str]:
    return [i.kind if isinstance(i, plan.Segment) else type(i).__name__ for i in p.instructions]


def test_motion_verbs_compile_to_their_segment_kinds(compile_ok):
    p = compile_ok(f"move to {A}\ngo to {B}\nmove joints to qdown\nwait 1 s\napproach {A} by 20 mm\ndepart 20 mm\nmove by trans(0 mm, 10 mm, 0 mm) in world")
    assert kinds(p) == ["line", "goal", "joints", "dwell", "line", "line", "line"]
    approach = p.instructions[4]
    np.testing.assert_allclose(approach.target.pose.position_m, (0.55, -0.15, 0.32), atol=1e-12)  # 20 mm back along the tool z (down)
    depart = p.instructions[5].target
    assert isinstance(depart, plan.RelativeTarget) and depart.frame == "tool" and depart.delta.position_m == (0.0, 0.0, -0.02)


def test_options_set_the_limits_and_profile(compile_ok):
    [s] = compile_ok(f"move to {A} speed 50 mm/s accel 200 mm/s^2 turn 30 deg/s profile smooth").instructions
    assert (s.limits.v_max_m_s, s.limits.a_max_m_s2, s.profile) == pytest.approx((0.05, 0.2, "minimum_jerk"))
    assert s.limits.w_max_rad_s == pytest.approx(np.radians(30))


def test_until_labels_become_flags_the_program_can_test(compile_ok):
    p = compile_ok(f"move to {A} until force > 5 N as hit or timeout 2 s as late\nif hit {{ stop }} else {{ wait 1 s }}")
    segment, branch, halt, jump, dwell = p.instructions
    assert segment.labels == ("hit", "late") and segment.timeout_s == 2.0 and segment.timeout_label == "late"
    assert branch == plan.Branch(plan.Flag("hit"), 4, branch.span)  # not hit: skip to the else block
    assert isinstance(halt, plan.Halt) and jump.target == 5 and dwell.kind == "dwell"
    assert p.flags == ("hit", "late")


def test_a_timeout_without_a_label_is_an_error_of_the_run_not_a_branch(compile_ok):
    [s] = compile_ok(f"move to {A} until contact or timeout 2 s").instructions
    assert s.timeout_label is None and s.timeout_s == 2.0 and not s.timeout_is_end


def test_static_loops_and_ifs_are_unrolled_at_compile_time(compile_ok):
    p = compile_ok("let k = 0\nwhile k < 3 { wait 1 s\n k = k + 1 }\nrepeat 2 { wait 2 s }\nif k == 3 { wait 3 s } else { stop }")
    assert [i.timeout_s for i in p.instructions] == [1.0, 1.0, 1.0, 2.0, 2.0, 3.0]


def test_a_measured_while_loop_becomes_a_branch_and_a_jump(compile_ok):
    p = compile_ok("while not contact { wait 100 ms }\nwait 1 s")
    branch, dwell, jump, after = p.instructions
    assert isinstance(branch.condition, plan.Negation) and branch.target == 3 and jump.target == 0


def test_only_numbers_may_change_inside_run_time_branches(error_of, compile_ok):
    error = error_of("let f = trans(0 mm, 0 mm, 1 mm)\nif contact { f = trans(0 mm, 0 mm, 2 mm) }")
    assert "branch that depends on the robot" in error.message and "only a number" in error.hint
    p = compile_ok("let k = 0\nif contact { k = 1 }")  # a number becomes a run-time variable
    assert [type(i).__name__ for i in p.instructions] == ["SetVariable", "Branch", "SetVariable"]


def test_procedures_are_inlined_with_checked_parameter_types(compile_ok, error_of):
    p = compile_ok(f"proc visit(f: frame, pause: time) {{ move to f\n wait pause }}\nvisit({A}, 1 s)\nvisit({B}, 2 s)")
    assert kinds(p) == ["line", "dwell", "line", "dwell"] and p.instructions[3].timeout_s == 2.0
    assert "length" in error_of("proc p(d: length) { wait 1 s }\np(3 s)").message
    assert "takes 1 argument" in error_of("proc p(d: length) { wait 1 s }\np()").message
    assert "calls itself" in error_of("proc p() { p() }\np()").message
    error = error_of("proc p(d: lenght) { wait 1 s }")  # found at the declaration, called or not
    assert "unknown parameter type" in error.message and error.hint == "did you mean 'length'?"


def test_an_error_inside_a_procedure_is_reported_once_for_all_its_calls(errors_of):
    errors = errors_of("proc p() { wait 3 mm }\np()\np()\np()")
    assert len(errors) == 1 and errors[0].line == 1


def test_all_errors_are_reported_not_only_the_first(errors_of):
    errors = errors_of("wait 2 mm\nconst a = 1 N + 1 s\nwait -1 s\nmove to trans(5 m, 0 m, 0 m)\nprint nope")
    assert [e.line for e in errors] == [1, 2, 3, 4, 5]


def test_a_failed_guarded_move_still_declares_its_labels(errors_of):
    errors = errors_of("move to trans(5 m, 0 m, 0 m) until contact as hit\nif hit { stop }")
    assert len(errors) == 1 and "reach" in errors[0].message


def test_guards_hold_to_the_end_of_their_block(compile_ok):
    p = compile_ok("wait 1 s\nif true { guard force < 10 N\n wait 2 s }\nwait 3 s")
    assert [len(i.guards) for i in p.instructions] == [0, 1, 0]


def test_compliance_applies_to_the_motions_inside_its_block(compile_ok):
    p = compile_ok(f"move to {A}\ncomply in tool on tool with z force 5 N limit 10 mm/s {{ wait 1 s }}\nwait 1 s")
    assert p.instructions[0].compliance is None and p.instructions[2].compliance is None
    c = p.instructions[1].compliance
    assert c.attached_to_tool and c.force_axes == (False, False, True, False, False, False)
    assert c.wrench_N[2] == 5.0 and c.velocity_limit[2] == pytest.approx(0.01)


@pytest.mark.parametrize(
    "header, message",
    [
        ("z force 5 N limit 10 mm/s, z hold", "twice"),
        ("z force 5 N limit 0 mm/s", "greater than zero"),
        ("z force 5 N limit 10 deg/s", "speed"),
        ("rz force 5 N limit 10 mm/s", "moment"),
        ("z moment 1 N m limit 10 deg/s", "force"),
        ("x stiffness -1 /s^2", "stiffness"),
        ("x deviation 5 mm, x force 2 N limit 5 mm/s", "position axes only"),
        ("x deviation 5 mm, x deviation 6 mm", "twice"),
    ],
)
def test_compliance_headers_are_checked(error_of, header, message):
    error = error_of(f"comply in world with {header} {{ wait 1 s }}")
    assert message in error.message + (error.hint or ""), error.format()


def test_settings_come_first_and_once(error_of):
    assert "before the first motion" in error_of("wait 1 s\ntool peg").message
    assert "given twice" in error_of("tool peg\ntool probe").message
    assert "top of the program" in error_of("if true { tool peg }").message
    assert "unknown tool" in error_of("tool gripper").message


def test_physical_checks(error_of):
    assert "cannot reach" in error_of("move to trans(1500 mm, 0 mm, 300 mm)").message
    assert "outside its limits" in error_of("move joints to joints(0 deg, 0 deg, 0 deg, 0 deg, 200 deg, 0 deg)").message
    obstacle = "obstacle ball sphere radius 50 mm at trans(550 mm, -150 mm, 200 mm) influence 100 mm\n"
    assert "inside its influence distance" in error_of(obstacle + f"move to {A}").message  # 50 mm from its surface
    assert "straight path" in error_of(obstacle + "move to trans(550 mm, -300 mm, 300 mm) * rotx(180 deg)\nmove to trans(550 mm, 0 mm, 300 mm) * rotx(180 deg)").message


def test_go_to_may_pass_obstacles_but_not_end_inside_their_influence(compile_ok, error_of):
    obstacle = "obstacle ball sphere radius 30 mm at trans(550 mm, -75 mm, 270 mm) influence 40 mm\n"
    compile_ok(obstacle + f"move to {A}\ngo to {B}")  # the straight path would pass 10 mm from the ball: go to may
    assert "inside its influence" in error_of(obstacle + "go to trans(550 mm, -75 mm, 300 mm) * rotx(180 deg)").message


def test_timeouts_and_waits_must_be_positive(error_of):
    assert "greater than zero" in error_of(f"move to {A} until contact or timeout 0 s").message
    assert "greater than zero" in error_of("wait -2 s").message
    assert "one timeout" in error_of(f"move to {A} until timeout 1 s or timeout 2 s").message


def test_an_until_condition_must_depend_on_the_robot(error_of):
    assert "always" in error_of(f"move to {A} until 1 mm < 2 mm").message


def test_includes_read_from_the_programs_folder_only(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "frames.cos").write_text(f"frame a = {A}\n")
    (tmp_path / "main.cos").write_text('include "parts/frames.cos"\nmove to a\n')
    assert len(compile_file(tmp_path / "main.cos").instructions) == 1

    (tmp_path / "escape.cos").write_text('include "../secret.cos"\n')
    with pytest.raises(CompileError, match="outside the program's folder"):
        compile_file(tmp_path / "escape.cos")
    (tmp_path / "abs.cos").write_text('include "/etc/passwd"\n')
    with pytest.raises(CompileError, match="outside the program's folder"):
        compile_file(tmp_path / "abs.cos")


def test_include_cycles_and_repeats_are_errors(tmp_path):
    (tmp_path / "a.cos").write_text('include "b.cos"\n')
    (tmp_path / "b.cos").write_text('include "a.cos"\n')
    with pytest.raises(CompileError) as info:
        compile_file(tmp_path / "a.cos")
    assert "cycle" in info.value.message and info.value.filename.endswith("b.cos")
    (tmp_path / "c.cos").write_text('include "d.cos"\ninclude "d.cos"\n')
    (tmp_path / "d.cos").write_text("const k = 1\n")
    with pytest.raises(CompileError, match="already included"):
        compile_file(tmp_path / "c.cos")


def test_errors_in_an_included_file_name_that_file(tmp_path):
    (tmp_path / "bad.cos").write_text("\nwait 3 mm\n")
    (tmp_path / "main.cos").write_text('include "bad.cos"\n')
    with pytest.raises(CompileError) as info:
        compile_file(tmp_path / "main.cos")
    assert info.value.filename.endswith("bad.cos") and info.value.line == 2
    assert "wait 3 mm" in info.value.format()


def test_source_text_cannot_include_without_a_folder(error_of):
    assert "no folder" in error_of('include "x.cos"').message


def test_unrolling_is_bounded(error_of):
    assert "more than" in error_of("repeat 20000 { wait 1 ms }").message
    assert "more than" in error_of("let k = 0\nwhile k < 1 { }").message


def test_a_failed_declaration_is_one_error_not_one_per_use(errors_of):
    errors = errors_of("frame a = trans(1 mm, 2 mm, 3)\nmove to a\nmove to a * rotx(10 deg)\nprint nope")
    assert [(e.line, "bare number" in e.message or "unknown name 'nope'" in e.message) for e in errors] == [(1, True), (4, True)]


def test_distance_to_takes_a_call(compile_ok):
    [segment] = compile_ok(f"move to {A} until distance to trans(550 mm, -150 mm, 250 mm) < 1 mm").instructions
    assert isinstance(segment.stops[0].condition.left, plan.DistanceValue)


def test_a_moving_path_is_made_of_world_poses(compile_ok):
    """The path's poses are world poses and replace `at` (docs/language.md, section 7), wherever `at` is."""
    p = compile_ok(
        "obstacle ball sphere radius 50 mm at trans(800 mm, 30 mm, 470 mm)\n"
        "    moving path (0 s: trans(800 mm, 30 mm, 470 mm), 2 s: trans(800 mm, 230 mm, 470 mm) * rotz(90 deg))\n"
    )
    [ball] = p.obstacles
    np.testing.assert_allclose(ball.pose_at(0.0)[0].position_m, (0.8, 0.03, 0.47), atol=1e-12)
    np.testing.assert_allclose(ball.pose_at(1.0)[0].position_m, (0.8, 0.13, 0.47), atol=1e-12)
    np.testing.assert_allclose(ball.pose_at(5.0)[0].matrix()[:3, :2], [[0, -1], [1, 0], [0, 0]], atol=1e-12)
    assert ball.pose == ball.pose_at(0.0)[0]  # its frame, as a value, is where the path starts


def test_distance_to_a_moving_obstacle_measures_to_where_it_is(compile_ok, error_of):
    moving = "obstacle ball sphere radius 50 mm at trans(800 mm, 0 mm, 400 mm) moving velocity (0 mm/s, 10 mm/s, 0 mm/s)\n"
    fixed = "obstacle post sphere radius 50 mm at trans(800 mm, 0 mm, 400 mm)\n"
    [until] = compile_ok(moving + "wait until distance to ball < 100 mm").instructions[0].stops
    assert until.condition.left.target == plan.ObstacleTarget("ball", plan.Pose((0.8, 0.0, 0.4)))
    [until] = compile_ok(fixed + "wait until distance to post < 100 mm").instructions[0].stops
    assert until.condition.left.target == plan.PoseTarget(plan.Pose((0.8, 0.0, 0.4)))
    error = error_of(moving + "wait until distance to (ball * trans(0 mm, 0 mm, 50 mm)) < 100 mm")
    assert "moves" in error.message and "distance to ball" in error.hint


def test_a_path_error_reports_the_closest_approach_and_where_it_is(error_of):
    """Not where the path enters the influence distance: the minimum distance, its point on the path and on the obstacle."""
    ball = "obstacle ball sphere radius 50 mm at trans(500 mm, 0 mm, 300 mm) influence 100 mm\n"
    path = "move to trans(600 mm, -150 mm, 300 mm) * rotx(180 deg)\nmove to trans(600 mm, 150 mm, 300 mm) * rotx(180 deg)\n"
    # the segment x = 600 mm passes the centre at 100 mm: 50 mm from the surface, at (600, 0, 300), 150 mm along
    message = error_of(ball + path).message
    assert "comes within 50 mm of obstacle 'ball'" in message and "influence distance (100 mm)" in message
    assert "closest at (600, 0, 300) mm on the path (150 mm from its start)" in message
    assert "to (550, 0, 300) mm on the obstacle's surface" in message
    # a path through the obstacle says so, with the depth of its deepest point
    through = path.replace("600 mm, 150", "400 mm, 150")  # (600, -150) -> (400, 150) crosses the centre
    assert "runs into obstacle 'ball': 50 mm deep at (500, 0, 300) mm on the path (180 mm from its start)" in error_of(ball + through).message


def test_a_thin_obstacle_between_path_samples_is_not_missed(error_of):
    """The closest approach is exact: a 2 mm sphere with a 3 mm influence in the middle of a 600 mm path is found."""
    speck = "obstacle speck sphere radius 2 mm at trans(600 mm, 1 mm, 300 mm) influence 3 mm\n"
    path = "move to trans(600 mm, -300 mm, 300 mm) * rotx(180 deg)\nmove to trans(600 mm, 300 mm, 300 mm) * rotx(180 deg)\n"
    assert "runs into obstacle 'speck'" in error_of(speck + path).message


POST = "tool peg\nobstacle post cylinder radius 40 mm length 400 mm at trans(500 mm, 0 mm, 200 mm)\n"
NEAR, FAR_SIDE = "trans(650 mm, -150 mm, 300 mm) * rotx(180 deg)", "trans(650 mm, 150 mm, 300 mm) * rotx(180 deg)"


def lines_of(errors) -> list[int]:
    return [e.line for e in errors]


def test_after_a_failed_motion_the_next_is_checked_from_its_intended_goal(errors_of):
    # line 4 has a wrong unit, but its goal is known: line 5 goes from there, clear of the post
    errors = errors_of(POST + f"move to {NEAR}\nmove to {FAR_SIDE} speed 10 deg\nmove to trans(350 mm, 150 mm, 300 mm) * rotx(180 deg)\n")
    assert lines_of(errors) == [4], [e.format() for e in errors]  # not a bogus obstacle error on line 5, from line 3's goal
    # an unreachable goal is a goal too: line 5's path from it runs into the post, and that is reported
    errors = errors_of(POST + f"move to {NEAR}\nmove to {FAR_SIDE} * trans(0 mm, 0 mm, -2 m)\nmove to {FAR_SIDE}\nmove by trans(-300 mm, -300 mm, 0 mm)\n")
    assert lines_of(errors) == [4, 6] and "runs into obstacle 'post'" in errors[1].message, [e.format() for e in errors]


def test_after_a_motion_whose_goal_is_unknown_the_checks_resume_at_the_next_absolute_motion(errors_of):
    errors = errors_of(
        POST + f"move to {NEAR}\nmove to nosuch\n"
        "move by trans(0 mm, 0 mm, 2 m)\n"  # relative to an unknown pose: not checked
        "move to trans(5 m, 0 mm, 0 mm) * rotx(180 deg)\n"  # absolute: checked again
    )
    assert lines_of(errors) == [4, 6], [e.format() for e in errors]
    # a loop whose first pass failed: the passes not compiled would have moved on, so the pose is unknown after it
    errors = errors_of(POST + f"move to {NEAR}\nrepeat 3 {{ move by trans(0 mm, 100 mm, 0 mm) speed 1 deg }}\nmove by trans(0 mm, 0 mm, 2 m)\n")
    assert lines_of(errors) == [4], [e.format() for e in errors]


def test_an_error_in_a_procedure_is_reported_once_naming_its_calls(errors_of):
    text = (
        "tool peg\n"
        "proc visit(f: frame) {\n"
        "    move to f speed 10 deg/s\n"  # line 3: wrong whatever the call
        "}\n"
        "proc twice(f: frame) {\n"
        "    visit(f)\n"
        "    visit(f * trans(0 mm, 10 mm, 0 mm))\n"
        "}\n"
        f"visit({A})\n"  # line 9
        f"twice({A})\n"  # line 10
        f"visit({B})\n"  # line 11
    )
    [error] = errors_of(text)
    assert error.line == 3 and "speed" in error.message
    assert error.notes == (
        "called from line 9",
        "the same statement fails when called from line 6 (in 'twice', called from line 10), "
        "line 7 (in 'twice', called from line 10) and line 11",
    )
    shown = error.format().splitlines()
    assert shown[-2:] == [f"  note: {error.notes[0]}", f"  note: {error.notes[1]}"]
    assert error.to_dict()["notes"] == list(error.notes)


def test_a_procedure_statement_failing_differently_per_call_is_one_error_with_its_first_call(errors_of):
    """One error per statement: each call's target is unreachable in its own way, the statement is reported once."""
    text = "proc visit(f: frame) {\n    move to f\n}\n" + "".join(f"visit(trans({x} m, 0 mm, 300 mm) * rotx(180 deg))\n" for x in (2, 3, 4))
    [error] = errors_of(text)
    assert (error.line, "(2000, 0, 300) mm" in error.message) == (2, True)
    assert error.notes == ("called from line 4", "the same statement fails when called from lines 5 and 6")
    # a call statement's own error is the call's, with no note
    [error] = errors_of("proc p(d: length) { depart d }\np(3 deg)\n")
    assert error.line == 2 and error.notes == ()

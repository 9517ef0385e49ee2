"""The plan: JSON export (golden files), targets, and the listing people read."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang import compile_file
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import rpy_matrix
from cosmos_lang.lang import plan
from cosmos_lang.lang.listing import listing

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("COSMOS_UPDATE_GOLDEN") == "1"  # regenerate after an intended change, then review the diff


def _normalised(value, root: str):
    """Plan JSON with paths relative to the repository and floats rounded to 1e-9."""
    if isinstance(value, dict):
        return {k: _normalised(v, root) for k, v in value.items() if k != "source"}
    if isinstance(value, list):
        return [_normalised(v, root) for v in value]
    if isinstance(value, float):
        return round(value, 9) + 0.0
    if isinstance(value, str) and value.startswith(root):
        return os.path.relpath(value, root)
    return value


@pytest.mark.parametrize("name", ["01_first_move", "05_peg_in_hole", "06_procedures_and_loops"])
def test_plan_json_matches_its_golden_file(name):
    program = ROOT / "programs" / f"{name}.cos"
    data = _normalised(json.loads(compile_file(program).to_json()), str(ROOT))
    golden = GOLDEN / f"{name}.plan.json"
    if UPDATE:
        golden.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    assert data == json.loads(golden.read_text()), f"the plan of {name} changed; COSMOS_UPDATE_GOLDEN=1 regenerates"


def test_plan_json_is_plain_json_with_si_values():
    data = json.loads(compile_file(ROOT / "programs" / "04_surface_following.cos").to_json())
    assert data["type"] == "Plan" and data["tool"]["name"] == "probe"
    comply = [i for i in data["instructions"] if i["type"] == "Segment" and i["compliance"]]
    assert comply and comply[0]["compliance"]["wrench_N"][2] == 10.0
    assert comply[0]["compliance"]["velocity_limit"][2] == pytest.approx(0.02)  # 20 mm/s in m/s
    spans = [i["span"] for i in data["instructions"]]
    assert all(s["line"] >= 1 and s["column"] >= 1 for s in spans)


def test_the_kinds_are_enum_members_that_the_json_writes_as_their_words(compile_ok):
    p = compile_ok(
        "here a\n"
        "move by trans(0 mm, 0 mm, 1 mm) in tool profile smooth until force z in a > 3 N or moment > 1 N m\n"
        "go to a\nwait 0.1 s\nmove joints to qdown\n"
    )
    segments = p.segments()
    assert [s.kind for s in segments] == [plan.SegmentKind.LINE, plan.SegmentKind.GOAL, plan.SegmentKind.DWELL,
                                          plan.SegmentKind.JOINTS]
    assert segments[0].profile is plan.Profile.MINIMUM_JERK and segments[0].target.frame is plan.FrameKind.TOOL
    force, moment = (stop.condition.left for stop in segments[0].stops)
    assert (force.kind, force.frame.kind, moment.kind, moment.frame.kind) == (
        plan.WrenchKind.FORCE, plan.FrameKind.CAPTURED, plan.WrenchKind.MOMENT, plan.FrameKind.WORLD)
    data = p.to_dict()["instructions"]
    words = [data[1]["kind"], data[1]["profile"], data[1]["target"]["frame"], data[1]["stops"][0]["condition"]["left"]["kind"]]
    assert words == ["line", "minimum_jerk", "tool", "force"] and all(type(w) is str for w in words)  # plain JSON strings


def test_a_kind_given_as_its_word_becomes_the_member_and_a_wrong_word_is_refused():
    assert plan.FrameSpec("tool").kind is plan.FrameKind.TOOL and plan.WrenchValue("moment", 2, plan.FrameSpec("world")).kind is plan.WrenchKind.MOMENT
    with pytest.raises(ValueError):
        plan.FrameSpec("elbow")
    with pytest.raises(ValueError, match="tool, the world or a fixed pose"):
        plan.RelativeTarget(Pose(), "captured")


angles = st.floats(-3.0, 3.0)


@given(st.tuples(angles, angles, angles), st.tuples(angles, angles, angles), st.sampled_from(["tool", "world", "fixed"]))
def test_a_relative_target_moves_by_the_delta_in_its_frame(rpy_start, rpy_delta, frame_kind):
    """`move by D in F`: the move is D's translation and rotation, expressed in F's axes."""
    start = Pose.from_matrix(_T(rpy_matrix(*rpy_start), (0.5, -0.1, 0.3)))
    delta = Pose.from_matrix(_T(rpy_matrix(*rpy_delta), (0.01, 0.02, -0.03)))
    frame = Pose.from_matrix(_T(rpy_matrix(0.3, -0.2, 1.0), (1.0, 2.0, 3.0)))
    target = plan.RelativeTarget(delta, frame if frame_kind == "fixed" else frame_kind).apply(start)
    R_axes = {"tool": start.rotation, "world": np.eye(3), "fixed": frame.rotation}[frame_kind]
    # independent statement: the displacement seen in F's axes is D
    np.testing.assert_allclose(R_axes.T @ (target.position - start.position), delta.position_m, atol=1e-12)
    np.testing.assert_allclose(R_axes.T @ target.rotation @ start.rotation.T @ R_axes, delta.rotation, atol=1e-9)


def _T(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def test_the_listing_numbers_instructions_and_names_their_source_lines():
    text = listing(compile_file(ROOT / "programs" / "05_peg_in_hole.cos"))
    lines = text.splitlines()
    assert "9 instructions, 4 motion segments" in lines[0]
    assert lines[2].split()[:2] == ["1", "line"] and "until force z in tool > 3 N as landed" in lines[2]
    assert lines[3].split()[:4] == ["2", "unless", "landed", "goto"]
    assert all(line.rstrip().rsplit(":", 1)[-1].isdigit() for line in lines[1:10])
    # then its tolerances, each with its line
    assert lines[10].startswith("2 tolerances")
    assert lines[11].split()[:2] == ["block.x:", "the"] and "uniform within +-3 mm" in lines[11] and lines[11].endswith(":20")


def test_the_listing_shows_turn_accel_and_profile_when_given(compile_ok):
    p = compile_ok(
        "frame p = trans(600 mm, 0 mm, 300 mm) * rotx(180 deg)\n"
        "move to p speed 100 mm/s accel 500 mm/s^2 turn 45 deg/s profile smooth\n"
        "go to p turn 30 deg/s\n"
        "move joints to qdown speed 30 deg/s accel 90 deg/s^2 profile smooth\n"
        "move to p\n"
    )
    line, goal, joints, plain = [row.split("  t.cos:")[0] for row in listing(p).splitlines()[1:]]
    assert "v<=100 mm/s  w<=45 deg/s  a<=500 mm/s^2  smooth" in line
    assert "v<=250 mm/s  w<=30 deg/s" in goal
    assert "qd<=30 deg/s  qdd<=90 deg/s^2  smooth" in joints
    assert plain.rstrip().endswith("v<=250 mm/s")  # the defaults are not repeated on every line


def test_the_listing_names_a_reading_s_fixed_frame(compile_ok):
    p = compile_ok(
        "frame surface = trans(600 mm, 0 mm, 0 mm) * rotx(180 deg)\n"
        "move to surface * trans(0 mm, 0 mm, -100 mm) until force z in surface > 3 N or position z in surface > -5 mm\n"
    )
    text = listing(p)
    assert "until force z in surface > 3 N" in text and "until position z in surface > -5 mm" in text  # not "in a fixed frame"

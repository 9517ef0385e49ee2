"""What a run reports, checked against its own recording: moving obstacles' poses, `distance to` them, errors.

Each test runs a short program on the simulated arm and recomputes the
quantity from the recording's channels (time, tool position, obstacle
positions, pose error, selection), independently of how the runtime computed it.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang import compile_source, load_recording
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.runtime.segment_runner import _to_polyline, _to_segment


def run(text: str, tmp_path):
    result, _ = run_plan(compile_source(text, "t.cos"), record=tmp_path / "r.npz")
    return result, load_recording(tmp_path / "r.npz")


def test_a_moving_path_passes_through_its_world_poses(tmp_path):
    """docs/language.md, section 7: the path's poses are world poses and replace `at` (they are not placed in `at`)."""
    text = """tool peg
start at qdown
obstacle ball sphere radius 20 mm at trans(800 mm, 30 mm, 470 mm) influence 10 mm
    moving path (0 s: trans(800 mm, 30 mm, 470 mm), 1 s: trans(800 mm, 230 mm, 470 mm))
wait 1.2 s
"""
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    ball = rec.obstacle_position_m[:, 0]
    t = rec.time_s
    # linear in time from (800, 30, 470) mm at 0 s to (800, 230, 470) mm at 1 s, held after
    expected = np.array([0.8, 0.03, 0.47]) + np.clip(t, 0.0, 1.0)[:, None] * np.array([0.0, 0.2, 0.0])
    np.testing.assert_allclose(ball, expected, atol=1e-9)
    assert ball[0] == pytest.approx([0.8, 0.03, 0.47], abs=1e-9)  # not (1600, 60, 940) mm: the start is where it was declared


def test_distance_to_a_moving_obstacle_is_to_where_it_is_at_that_tick(tmp_path):
    """`until distance to ball > 350 mm` fires on the first tick the recording puts the ball that far away."""
    # the tool starts at about (596, -150, 501) mm: the ball starts 300 mm below it and moves along +y
    text = """tool peg
start at qdown
obstacle ball sphere radius 20 mm at trans(600 mm, -150 mm, 200 mm) influence 10 mm
    moving velocity (0 mm/s, 200 mm/s, 0 mm/s)
print distance to ball
wait until distance to ball > 350 mm or timeout 3 s as late
expect not late
"""
    plan = compile_source(text, "t.cos")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    ball = rec.obstacle_position_m[:, 0]
    np.testing.assert_allclose(ball[0], [0.6, -0.15, 0.2], atol=1e-9)
    distance = np.linalg.norm(rec.position_m - ball, axis=1)
    wait = plan.instructions.index(plan.segments()[0])
    ticks = np.flatnonzero(rec.instruction == wait)
    assert distance[ticks[-1]] > 0.35 >= distance[ticks[-2]]  # the condition held first on the segment's last tick
    assert rec.time_s[ticks[-1]] > 0.5  # the ball had moved on: not the distance to where it was declared (300 mm)
    # `print distance to ball`, before the wait, measured to where the ball was then (the last tick before it)
    printed_m = float(result.printed[0].split()[0]) * 1e-3
    assert printed_m == pytest.approx(distance[ticks[0] - 1], abs=1e-4)


def test_the_max_error_of_a_force_controlled_motion_is_that_of_its_position_axes(tmp_path):
    """The summary's max error is |Omega C^T e| over the segment's ticks, C the compliance frame (here the tool's)."""
    text = """tool peg
start at qdown
fixture table box size(400 mm, 400 mm, 20 mm) at trans(600 mm, -150 mm, 290 mm)
move to trans(600 mm, -150 mm, 330 mm) * rotx(180 deg) speed 200 mm/s
move by trans(0 mm, 0 mm, 60 mm) in tool speed 20 mm/s until force z in tool > 3 N as touched or timeout 5 s
comply in tool with z force 10 N limit 20 mm/s {
    move by trans(60 mm, 0 mm, 0 mm) speed 30 mm/s
}
depart 30 mm
"""
    plan = compile_source(text, "t.cos")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    for segment in result.segments:
        # every compliance frame of this program is the tool's (a position-only motion's error does not depend on it)
        ticks = rec.instruction == segment.instruction
        e_frame = np.einsum("nji,nj->ni", rec.rotation[ticks], rec.error[ticks, :3])  # C^T e, C = R_world_tool
        expected_mm = 1e3 * np.max(np.linalg.norm(rec.selection[ticks, :3] * e_frame, axis=1))
        assert segment.max_error_mm == pytest.approx(expected_mm, rel=1e-9, abs=1e-9), segment.statement
    slide = result.segments[2]
    assert plan.instructions[slide.instruction].compliance.force_axes[2]
    assert slide.max_error_mm > 0.5  # the sliding axis lags: not the 0.00 mm of a motion whose force axis hid it
    assert rec.meta["summary"]["segments"][2]["max_error_mm"] == slide.max_error_mm  # the recording says the same


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=9, max_size=9), st.booleans())
def test_the_distance_to_a_line_segment_is_the_polylines(coordinates, degenerate):
    """A line's deviation is measured in plain Python (segment_runner._to_segment); it is the polyline
    measure's (numpy) on the same two points, to 1e-12 m, a zero-length segment included."""
    a, b, p = (coordinates[i : i + 3] for i in (0, 3, 6))
    if degenerate:
        b = list(a)
    expected = _to_polyline(np.array([a, b], dtype=float), np.array(p, dtype=float))
    assert abs(_to_segment(a, b, p) - expected) <= 1e-12

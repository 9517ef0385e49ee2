"""The runtime's faults, each provoked by a program a user could write, on the simulated PUMA.

Every fault ends the run as failed, says what happened in one line, ends its segment with an
`end` event whose outcome is the fault, and keeps the recording: every tick up to the fault,
with its meta status. What each fault reports is checked against the recording (the joint
rates, the tool's height, MuJoCo's applied torques), not against the message alone.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from cosmos_lang import compile_source, load_recording
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.runtime.segment_runner import (
    PENETRATION_FAULT_M,
    RUNAWAY_FACTOR,
    SATURATION_EVENT_S,
    SATURATION_FAULT_S,
)

DOWN = "rotx(180 deg)"
TABLE = "fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)"  # its top at z = 250 mm
TABLE_TOP_M = 0.250


def run(text: str, tmp_path):
    plan = compile_source(text, "t.cos")
    result, recording = run_plan(plan, record=tmp_path / "r.npz")
    return plan, result, recording, load_recording(tmp_path / "r.npz")


def assert_fault_recorded(result, recording, loaded, line: int, outcome: str = "fault") -> str:
    """The run failed at `line` with `outcome`; the saved recording says so and holds every tick up to it.

    Returns the segment's detail (what the user is told after `line N: fault: `)."""
    last = result.segments[-1]
    assert result.status == "failed" and (last.line, last.outcome) == (line, outcome)
    assert result.message == f"line {line}: {outcome}: {last.detail}"
    end = [e for e in loaded.events if e["kind"] == "end"][-1]
    assert (end["line"], end["outcome"]) == (line, outcome) and end["message"] == f"{outcome}: {last.detail}"
    assert loaded.events[-1]["kind"] in ("end", "saturation")  # nothing ran after the fault
    times = [e["time_s"] for e in loaded.events]
    assert times == sorted(times)  # docs/recording.md: the events are in time order
    assert loaded.meta["status"] == "failed" and loaded.meta["message"] == result.message
    assert loaded.meta["traceback"] is None  # a fault of the task, not a bug of COSMOS
    # every tick up to the fault, and the saved file is the run's
    dt = 1.0 / loaded.meta["servo_rate_hz"]
    assert loaded.ticks == recording.ticks == round(result.simulated_s / dt)
    np.testing.assert_allclose(np.diff(loaded.time_s), dt, rtol=1e-9)
    assert loaded.time_s[-1] == pytest.approx(end["time_s"] - dt, abs=1e-9)  # the fault's tick is the last
    assert loaded.line[-1] == line and loaded.instruction[-1] == last.instruction
    np.testing.assert_array_equal(loaded.q_rad, recording.q_rad)
    return last.detail


def saturated_stretches(saturated: np.ndarray) -> list[tuple[int, int]]:
    """(first tick, number of ticks) of each run of saturated ticks."""
    edges = np.diff(np.concatenate([[0], saturated.astype(int), [0]]))
    return [(int(a), int(b - a)) for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))]


def test_a_joint_move_far_beyond_the_arms_speed_is_a_runaway(tmp_path):
    # joint 6 asked to turn 440 deg at 3000 deg/s: the motors follow until the runtime calls it a runaway
    text = """tool peg
start at qdown
move joints to joints(0 deg, 45 deg, -180 deg, 0 deg, -45 deg, -260 deg) speed 3000 deg/s accel 100000 deg/s^2 profile trapezoidal
"""
    plan, result, recording, loaded = run(text, tmp_path)
    detail = assert_fault_recorded(result, recording, loaded, line=3)
    limit = RUNAWAY_FACTOR * plan.controller.joint_velocity_limit_rad_s  # [rad/s] 4 x 3 rad/s
    match = re.fullmatch(rf"runaway: joint 6 at (-?[\d.]+) rad/s, beyond {limit:g} rad/s \(t = ([\d.]+) s\)", detail)
    assert match, detail
    # the measured rates: below the limit on every tick but the last, where joint 6 went beyond it
    qd = loaded.qd_rad_s
    assert np.abs(qd[:-1]).max() <= limit < abs(qd[-1, 5])
    assert int(np.argmax(np.abs(qd[-1]))) == 5
    assert float(match[1]) == pytest.approx(qd[-1, 5], abs=0.05)
    assert float(match[2]) == pytest.approx(loaded.time_s[-1] + 1e-3, abs=1e-6)


def test_a_fast_move_into_a_fixture_is_a_penetration_fault(tmp_path):
    # a line down into the table at 2 m/s: the impact drives the peg deeper than the contact model holds
    text = f"""tool peg
start at qdown
{TABLE}
gains bandwidth 40 rad/s
move to trans(550 mm, -150 mm, 450 mm) * {DOWN}
move to trans(550 mm, -150 mm, 100 mm) * {DOWN} speed 2000 mm/s accel 20000 mm/s^2 profile trapezoidal
"""
    _, result, recording, loaded = run(text, tmp_path)
    detail = assert_fault_recorded(result, recording, loaded, line=6)
    match = re.fullmatch(r"the tool went (\d+) mm into fixture 'table' \(t = ([\d.]+) s\): the simulation cannot be trusted",
                         detail)
    assert match, detail
    depth_mm = float(match[1])
    assert depth_mm > PENETRATION_FAULT_M * 1e3
    # independently, from the controller's model: the peg's tip (the tool point, pointing down) was below the
    # table's top by about that depth (the recording's last tick is one servo period before the check)
    tip_below_mm = (TABLE_TOP_M - loaded.position_m[-1, 2]) * 1e3
    assert tip_below_mm == pytest.approx(depth_mm, abs=1.5), (tip_below_mm, depth_mm)  # the depth is in whole mm


def test_a_goal_deep_in_a_fixture_with_stiff_gains_saturates_the_motors_until_it_is_a_fault(tmp_path):
    text = f"""tool peg
start at qdown
{TABLE}
gains bandwidth 60 rad/s
move to trans(550 mm, -150 mm, 300 mm) * {DOWN}
go to trans(550 mm, -150 mm, 150 mm) * {DOWN}
"""
    _, result, recording, loaded = run(text, tmp_path)
    detail = assert_fault_recorded(result, recording, loaded, line=6)
    match = re.fullmatch(rf"the motor torques stayed at their limits for {SATURATION_FAULT_S:g} s \(from t = ([\d.]+) s\): "
                         r"the gains are too high for the servo rate, or the task asks more than the motors can give", detail)
    assert match, detail
    # the recording: saturated on every tick of the last second, not on the one before
    dt = 1.0 / loaded.meta["servo_rate_hz"]
    n = round(SATURATION_FAULT_S / dt)
    first, length = saturated_stretches(loaded.saturated)[-1]
    assert (first, length) == (loaded.ticks - n, n)
    assert float(match[1]) == pytest.approx(loaded.time_s[first], abs=0.005)
    # MuJoCo's own account: on each of those ticks some motor applied exactly its limit
    limits = np.array([link.torque_limit_Nm for link in load_arm_params().links])  # [N m] the run's arm
    at_limit = np.isclose(np.abs(loaded.tau_applied_Nm), limits, rtol=1e-9, atol=0.0).any(axis=1)
    assert at_limit[first:].all()
    # the stretch that ended the run is an event too, at its start
    event = [e for e in loaded.events if e["kind"] == "saturation"][-1]
    assert event["time_s"] == pytest.approx(loaded.time_s[first], abs=1e-9)
    assert event["message"] == f"motor torques at their limits for {SATURATION_FAULT_S * 1e3:.0f} ms"


def test_every_stretch_of_saturation_of_20_ms_or_more_is_an_event_in_its_place(tmp_path):
    # fast moves saturate the motors briefly; the second is cut short by its timeout while saturated (a timeout
    # ends a motion at once; a condition would brake it), so its stretch goes on into the third motion
    text = f"""tool peg
start at qdown
frame a = trans(600 mm, -150 mm, 300 mm) * {DOWN}
frame b = trans(600 mm, 150 mm, 300 mm) * {DOWN}
move to a speed 1500 mm/s accel 20000 mm/s^2 profile trapezoidal
move to b speed 1500 mm/s accel 20000 mm/s^2 profile trapezoidal until timeout 80 ms as late  # ends at once, saturated
move to a speed 1500 mm/s accel 20000 mm/s^2 profile trapezoidal
"""
    _, result, _, loaded = run(text, tmp_path)
    assert result.ok, result.message
    dt = 1.0 / loaded.meta["servo_rate_hz"]
    long = [(k, n) for k, n in saturated_stretches(loaded.saturated) if n >= round(SATURATION_EVENT_S / dt)]
    events = [e for e in loaded.events if e["kind"] == "saturation"]
    assert len(long) >= 2  # the program does saturate (else this test tests nothing)
    assert [(e["time_s"], e["message"]) for e in events] == [
        (pytest.approx(loaded.time_s[k], abs=1e-9), f"motor torques at their limits for {n * dt * 1e3:.0f} ms") for k, n in long
    ]
    spanning = [k for k, n in long if loaded.instruction[k] != loaded.instruction[k + n - 1]]
    assert spanning  # one stretch went on past the end of its motion
    times = [e["time_s"] for e in loaded.events]
    assert times == sorted(times)


def test_a_target_below_a_fixtures_top_is_not_reached(tmp_path):
    # the target is 20 mm inside the table: the peg rests on its top and never settles at the target
    text = f"""tool peg
start at qdown
{TABLE}
move to trans(550 mm, -150 mm, 300 mm) * {DOWN}
move to trans(550 mm, -150 mm, 230 mm) * {DOWN} speed 50 mm/s
"""
    _, result, recording, loaded = run(text, tmp_path)
    detail = assert_fault_recorded(result, recording, loaded, line=5, outcome="not reached")
    match = re.fullmatch(r"([\d.]+) mm and ([\d.]+) deg from the target after ([\d.]+) s", detail)
    assert match, detail
    # physics: the peg rests on the top, 20 mm above the target, less the contact's give (under a mm at ~10 N)
    assert 19.0 < float(match[1]) <= 20.0
    # the figures are the recording's last tick: the largest error along the world axes (every axis is stiff)
    assert float(match[1]) == pytest.approx(np.abs(loaded.error[-1, :3]).max() * 1e3, abs=0.05)
    assert float(match[2]) == pytest.approx(np.degrees(np.abs(loaded.error[-1, 3:]).max()), abs=0.05)
    assert TABLE_TOP_M - 0.001 < loaded.position_m[-1, 2] < TABLE_TOP_M + 1e-4
    segment = result.segments[-1]
    assert float(match[3]) == pytest.approx(segment.duration_s, abs=0.05)
    assert not loaded.saturated[loaded.instruction == segment.instruction].any()  # a plain press: no fault of the motors


def test_an_obstacle_moving_into_the_arm_is_a_penetration_fault(tmp_path):
    # a moving obstacle is not checked at compile time: at 4 m/s no repulsion gets the arm out of its way
    text = """tool peg
start at qdown
obstacle shuttle box size(200 mm, 60 mm, 600 mm) at trans(600 mm, 400 mm, 500 mm)
    moving velocity (0 mm/s, -4000 mm/s, 0 mm/s)
wait 1 s
"""
    _, result, recording, loaded = run(text, tmp_path)
    detail = assert_fault_recorded(result, recording, loaded, line=5)
    match = re.fullmatch(r"(link\d) went (\d+) mm into obstacle 'shuttle' \(t = ([\d.]+) s\): the simulation cannot be trusted",
                         detail)
    assert match, detail
    assert float(match[2]) > PENETRATION_FAULT_M * 1e3
    # independently, the controller's own distance (coal, at the parameter rate): the arm and the box overlapped
    assert loaded.clearance_m[-1, 0] < 0.0

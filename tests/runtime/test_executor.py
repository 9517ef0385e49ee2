"""The executor on the simulated PUMA: programs end as they should, and every failure keeps its recording."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang import compile_source, load_recording
from cosmos_lang.lang.api import compile_file
from cosmos_lang.runtime.api import run_plan

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((ROOT / "programs").glob("*.cos"))
DOWN = "rotx(180 deg)"


def run(text: str, tmp_path, **options):
    result, recording = run_plan(compile_source(text, "t.cos"), record=tmp_path / "r.npz", **options)
    return result, recording, load_recording(tmp_path / "r.npz")


def test_a_first_program_reaches_its_goals(tmp_path):
    result, recording = run_plan(compile_file(ROOT / "programs" / "01_first_move.cos"), record=tmp_path / "r.npz")
    assert result.ok, result.message
    assert [s.outcome for s in result.segments] == ["reached"] * 4
    assert all(e.passed for e in result.expectations) and len(result.expectations) == 3
    # the recording holds every servo tick, at the servo period, from the start
    dt = np.diff(recording.time_s)
    np.testing.assert_allclose(dt, 1e-3, rtol=1e-9)
    assert recording.ticks == round(result.simulated_s / 1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_every_example_program_runs_to_success(path, tmp_path):
    result, recording = run_plan(compile_file(path), record=tmp_path / "r.npz")
    assert result.ok, result.message
    assert result.expectations and all(e.passed for e in result.expectations)
    if recording.clearance_m.shape[1]:  # obstacle programs: positive clearance throughout
        assert np.min(recording.clearance_m) > 0.0


@pytest.mark.slow
def test_surface_following_keeps_its_force_in_band(tmp_path):
    plan = compile_file(ROOT / "programs" / "04_surface_following.cos")
    result, rec = run_plan(plan, record=tmp_path / "r.npz")
    assert result.ok, result.message
    slide = [s for s in result.segments if s.statement.startswith("move by trans(0 mm, 300 mm")][0]
    ticks = rec.instruction == slide.instruction
    force_z = rec.wrench_frame[ticks, 2]  # the surface frame's normal (into the table)
    assert force_z.min() > 9.0 and force_z.max() < 11.0, (force_z.min(), force_z.max())  # the program's band, every tick
    travelled = rec.position_m[ticks][-1] - rec.position_m[ticks][0]
    assert travelled[1] == pytest.approx(0.3, abs=0.002)


def test_a_guard_that_does_not_hold_stops_the_task_safely(tmp_path):
    text = f"""tool peg
start at qdown
fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)
guard force < 5 N
move to trans(550 mm, -150 mm, 300 mm) * {DOWN}
move to trans(550 mm, -150 mm, 230 mm) * {DOWN} speed 20 mm/s
wait 1 s
"""
    result, recording, loaded = run(text, tmp_path)
    assert result.status == "failed" and "guard at line 4" in result.message and "line 6" in result.message
    assert [s.outcome for s in result.segments] == ["reached", "guard"]  # the wait never ran
    kinds = [e["kind"] for e in loaded.events]
    assert "safe stop" in kinds
    # the safe stop holds the pose: the arm ends at rest, where it was when the guard tripped
    assert np.abs(loaded.qd_rad_s[-1]).max() < 0.05
    assert loaded.ticks == recording.ticks and loaded.meta["status"] == "failed"


def test_an_unhandled_timeout_fails_the_run_and_a_labelled_one_is_a_flag(tmp_path):
    result, _, loaded = run("tool peg\nstart at qdown\nwait until contact or timeout 0.3 s\nwait 1 s\n", tmp_path)
    assert result.status == "failed" and "timeout" in result.message and "line 3" in result.message
    assert len(result.segments) == 1 and loaded.ticks > 0
    text = 'tool peg\nstart at qdown\nwait until contact or timeout 0.3 s as late\nif late { print "late" }\n'
    result, _, _ = run(text, tmp_path)
    assert result.ok and result.printed == ["late"]


def test_a_failed_expectation_fails_the_run_but_the_program_goes_on(tmp_path):
    text = "tool peg\nstart at qdown\nwait 100 ms\nexpect contact\nwait 100 ms\nexpect not contact\n"
    result, _, loaded = run(text, tmp_path)
    assert result.status == "failed" and "line 4" in result.message
    assert [e.passed for e in result.expectations] == [False, True]
    assert len(result.segments) == 2
    assert [e["passed"] for e in loaded.expectations] == [False, True]


def test_stop_ends_the_run_as_failed(tmp_path):
    result, _, _ = run("tool peg\nstart at qdown\nwait 100 ms\nstop\nwait 1 s\n", tmp_path)
    assert result.status == "failed" and "line 4" in result.message and "stop" in result.message
    assert len(result.segments) == 1


def test_absurd_gains_are_a_fault_with_the_recording_kept(tmp_path):
    text = f"""tool peg
start at qdown
rates servo 100 Hz parameters 50 Hz
gains stiffness 100000 /s^2 damping 300 /s
move to trans(500 mm, -150 mm, 350 mm) * {DOWN}
"""
    result, _, loaded = run(text, tmp_path)
    assert result.status == "failed" and "fault" in result.message
    assert loaded.ticks > 0 and loaded.meta["status"] == "failed"


def test_a_run_longer_than_its_duration_limit_is_stopped(tmp_path):
    result, _, loaded = run("tool peg\nstart at qdown\nwait 5 s\n", tmp_path, duration_limit_s=0.5)
    assert result.status == "failed" and "duration limit" in result.message
    assert loaded.time_s[-1] == pytest.approx(0.5, abs=0.01)


def test_flags_branch_the_plan_at_run_time(tmp_path):
    text = f"""tool peg
start at qdown
fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)
move to trans(550 mm, -150 mm, 280 mm) * {DOWN}
move to trans(550 mm, -150 mm, 240 mm) * {DOWN} speed 20 mm/s until force z in tool > 3 N as touched
if touched {{ print "touched at", position z in world }} else {{ print "missed" }}
expect touched
"""
    result, _, _ = run(text, tmp_path)
    assert result.ok, result.message
    assert result.segments[1].outcome == "stopped" and result.segments[1].label == "touched"
    text_printed = result.printed[0]
    assert text_printed.startswith("touched at") and 249.0 < float(text_printed.split()[2]) < 251.5  # the table top, 250 mm


class BrokenObserver:
    """A live view with a bug: its `tick` raises at the `after`-th tick (an observer is a public seam of Executor)."""

    def __init__(self, after: int):
        self.after, self.ticks = after, 0

    def tick(self, t_s, recorder):
        self.ticks += 1
        if self.ticks == self.after:
            self.draw_the_arm(recorder)

    def draw_the_arm(self, recorder):
        raise RuntimeError("the view lost its arm")


def test_a_bug_inside_a_run_is_one_line_with_its_traceback_kept_in_the_result_and_the_recording(tmp_path):
    observer = BrokenObserver(after=300)  # the settle is 50 ticks: this is inside the first motion
    result, recording, loaded = run(f"tool peg\nstart at qdown\nmove to trans(500 mm, -150 mm, 350 mm) * {DOWN}\nwait 1 s\n",
                                    tmp_path, observers=(observer,))
    line = "internal error (a bug in COSMOS): RuntimeError: the view lost its arm"
    assert result.status == "failed" and result.message == line and not result.ok
    # the traceback names the function that raised and the runtime's code it came through
    assert result.traceback.startswith("Traceback (most recent call last):")
    assert "in draw_the_arm" in result.traceback and "in _tick" in result.traceback
    assert result.traceback.rstrip().endswith("RuntimeError: the view lost its arm")
    assert loaded.meta["traceback"] == result.traceback and loaded.meta["summary"]["traceback"] == result.traceback
    assert loaded.meta["status"] == "failed" and loaded.meta["message"] == line
    # the recording was written, with every tick up to the one whose observer raised (logged before it is drawn)
    assert loaded.ticks == recording.ticks == observer.ticks == 300
    assert loaded.line[-1] == 3
    fault = loaded.events[-1]
    assert (fault["kind"], fault["line"], fault["message"]) == ("fault", 3, line)


def test_an_instruction_the_executor_has_no_case_for_is_a_bug_not_a_silent_skip(tmp_path):
    @dataclasses.dataclass(frozen=True)
    class Teleport:  # what a compiler ahead of its executor would emit
        span: object

    plan = compile_source("tool peg\nstart at qdown\nwait 10 ms\nprint \"after\"\n", "t.cos")
    plan = dataclasses.replace(plan, instructions=(plan.instructions[0], Teleport(plan.instructions[0].span), plan.instructions[1]))
    result, _ = run_plan(plan)
    assert result.status == "failed" and result.printed == []  # the run stopped there
    assert result.message == "internal error (a bug in COSMOS): TypeError: the executor has no case for a Teleport instruction"


def test_a_run_without_a_bug_keeps_no_traceback(tmp_path):
    result, _, loaded = run("tool peg\nstart at qdown\nwait 100 ms\n", tmp_path)
    assert result.ok and result.traceback is None and loaded.meta["traceback"] is None


def test_every_meta_key_a_run_writes_is_documented(tmp_path):
    _, recording = run_plan(compile_source("tool peg\nstart at qdown\nwait 10 ms\n", "t.cos"))
    doc = (ROOT / "docs" / "recording.md").read_text()
    meta_table = doc[doc.index("### `meta`") : doc.index("## Example")]
    missing = [key for key in recording.meta if f"`{key}`" not in meta_table]
    assert not missing

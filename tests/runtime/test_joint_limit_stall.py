"""A motion that stalls at a joint limit says so: which joint, its angle, the limit (issue 12).

The run is real (the simulated PUMA, the controller and its joint-limit potential). The compiler
refuses `move by rotz(179 deg) in tool` from `qdown` (`World.path_joint_limits`), so the plan is
built through the API the way the check cannot see: the program is compiled with the turn that
passes, and its segment's target is then replaced by the one that does not.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan as P
from cosmos_lang.lang.api import compile_source
from cosmos_lang.runtime import outcome as O
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.runtime.segment_runner import joint_limit_note
from cosmos_lang.robot.puma560 import Puma560

ARM = Puma560("peg")


def unchecked_turn(deg: float) -> P.Plan:
    """`move by rotz(deg) in tool` from qdown with the peg, whatever the compile-time checks say of it."""
    passing = compile_source("tool peg\nstart at qdown\nmove by rotz(-10 deg) in tool\n", "turn.cos")
    [segment] = passing.instructions
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    segment = dataclasses.replace(segment, target=P.RelativeTarget(Pose.from_matrix(T), "tool"))
    source = passing.source.replace("rotz(-10 deg)", f"rotz({deg:g} deg)")
    return dataclasses.replace(passing, source=source, instructions=(segment,))


def test_the_note_names_each_joint_within_the_margin_of_a_limit():
    q = np.radians([0.0, 45.0, -180.0, 168.8, -45.0, 264.6])
    note = joint_limit_note(q, ARM.q_min, ARM.q_max, np.radians(4.3))
    assert note == ("; joint 4 at its limit (168.8 deg, the limit is 170 deg)"
                    "; joint 6 at its limit (264.6 deg, the limit is 266 deg)")
    assert joint_limit_note(np.radians([0, 45, -180, 0, -45, 180]), ARM.q_min, ARM.q_max, np.radians(4.3)) == ""
    low = np.radians([-157.0, 45.0, -180.0, 0.0, -45.0, 0.0])
    assert joint_limit_note(low, ARM.q_min, ARM.q_max, np.radians(4.3)) == "; joint 1 at its limit (-157.0 deg, the limit is -160 deg)"


def test_a_turn_past_joint_6s_limit_is_not_reached_and_says_joint_6_is_at_its_limit():
    result, recording = run_plan(unchecked_turn(179.0))
    [segment] = result.segments
    assert segment.outcome == O.SegmentOutcome.NOT_REACHED
    q6_deg = np.degrees(recording.channels["q_rad"][-1, 5])
    assert 266.0 - 4.3 < q6_deg < 266.0  # the potential holds it a little off the limit
    assert segment.detail.endswith(f"; joint 6 at its limit ({q6_deg:.1f} deg, the limit is 266 deg)")
    assert segment.statement == "move by rotz(179 deg) in tool"


@pytest.mark.slow
def test_the_compile_time_margin_separates_turns_that_arrive_from_turns_that_stall():
    """The check's margin (half the potential's zone, 4.3 deg) against the arm: a turn that keeps
    5 deg from joint 6's limit arrives, one that asks for 2 deg from it stalls (with the note)."""
    reached, _ = run_plan(unchecked_turn(81.0))  # joint 6 to 261 deg: the check accepts it
    assert reached.segments[0].outcome == O.SegmentOutcome.REACHED
    stalled, _ = run_plan(unchecked_turn(84.0))  # to 264 deg: the check refuses it (LIMIT_ZONE)
    assert stalled.segments[0].outcome == O.SegmentOutcome.NOT_REACHED and "; joint 6 at its limit (" in stalled.segments[0].detail

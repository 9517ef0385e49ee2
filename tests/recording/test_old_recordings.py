"""Recordings written by an earlier COSMOS still load, give their plan back and replay.

The fixtures were written by commit 7dbcd03 (main before issue 12), and only thinned since:

* `every_kind-7dbcd03.npz`: `cosmos run every_kind.cos` in this folder (a program with every kind of
  instruction, target, reading, frame and obstacle motion a plan had then), its channels cut to 40
  ticks spread over the run; `meta`, `events` and `expectations` as that version wrote them.
* `repl-7dbcd03.npz`: a REPL session (two moves, an obstacle declared between them, an `expect`, a
  `print`) saved with `record`, a recording joined from two runs (`runtime.session.concatenate`), cut
  to 30 ticks.

A plan dataclass that gains a field must give it a default, or these stop loading (and so would every
recording users have): this test says so before a user does.
"""

from __future__ import annotations

import json
from pathlib import Path

import meshcat
import pytest

from cosmos_lang import load_recording
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan as P
from cosmos_lang.lang.plan import Plan
from cosmos_lang.recording.meta import RecordingMeta
from cosmos_lang.setpoints.task import TaskSpace
from cosmos_lang.viz.geometry import scene_view
from cosmos_lang.viz.replay import recorded_plan, replay_into
from cosmos_lang.viz.windows import StaticWindow

FIXTURES = Path(__file__).parent / "fixtures"
OLD = sorted(FIXTURES.glob("*-7dbcd03.npz"))


ADDED_SINCE = {"j_max_m_s3": 40.0, "j_max_rad_s3": 80.0, "blend_m": 0.0, "coulomb_slew_1_s": None, "joint_rate_filter_hz": 100.0, "disturbance_observer_rad_s": None, "disturbance_limit_fraction": 0.3, "velocity_limit_filter_hz": None,
               "identify_model": False, "tolerances": [], "friction": None, "null_space_joint_limits": None,
               "null_space_limit_zone_rad": 0.35, "null_space_limit_accel_rad_s2": 200.0,
               "robot": {"type": "RobotChoice", "source": "built-in", "name": "puma560", "path": ""},
               "null_space_link_avoidance": None, "force_free_after_s": None, "disturbance_task_only": None,
               "obstacle_circulation": None, "obstacle_circulation_gain": 1.0}  # fields newer than the fixtures, at their defaults


def _holds(new, old) -> bool:
    """`new` is `old` plus only the fields added since, each at its default."""
    if isinstance(old, dict) and isinstance(new, dict):
        extra = set(new) - set(old)
        return all(k in ADDED_SINCE and new[k] == ADDED_SINCE[k] for k in extra) and all(
            k in new and _holds(new[k], v) for k, v in old.items())
    if isinstance(old, list) and isinstance(new, list):
        return len(old) == len(new) and all(_holds(a, b) for a, b in zip(new, old))
    return new == old


def test_the_fixtures_are_there():
    assert [p.name for p in OLD] == ["every_kind-7dbcd03.npz", "repl-7dbcd03.npz"]


@pytest.mark.parametrize("path", OLD, ids=lambda p: p.name)
def test_an_old_recording_gives_its_plan_back_whole(path):
    recording = load_recording(path)
    stored = recording.meta["plan"]
    plan = Plan.from_dict(stored)
    assert _holds(json.loads(json.dumps(plan.to_dict())), stored)  # nothing lost; what the format gained since takes its default
    assert [o.name for o in plan.obstacles] == recording.obstacle_names
    assert len(plan.instructions) > max(recording.instruction)  # the channels index its instructions
    meta = RecordingMeta.from_dict(recording.meta)
    assert _holds(json.loads(json.dumps(meta.to_dict())), recording.meta) and list(meta.to_dict()) == list(recording.meta)
    assert (meta.run is None) == path.name.startswith("repl")  # `cosmos run` stamps its recordings; a session does not


def test_the_old_plan_has_typed_kinds_and_poses():
    plan = recorded_plan(load_recording(FIXTURES / "every_kind-7dbcd03.npz"))
    segments = plan.segments()
    assert {s.kind for s in segments} == set(P.SegmentKind) - {P.SegmentKind.PATH}  # paths are newer than the fixture
    frames = [s.target.frame for s in segments if isinstance(s.target, P.RelativeTarget)]
    assert frames[:2] == [P.FrameKind.WORLD, P.FrameKind.TOOL] and isinstance(frames[2], Pose)  # `in above`
    assert plan.tool.name == "probe" and dict(plan.tool.options) == {"length": 0.1, "tip": 0.008}
    assert plan.fixtures[0].name == "table" and plan.controller.task is TaskSpace.POSE


@pytest.mark.parametrize("path", OLD, ids=lambda p: p.name)
def test_an_old_recording_replays(path):
    recording = load_recording(path)
    view = scene_view(recorded_plan(recording))
    assert [o.name for o in view.obstacles] == recording.obstacle_names
    animation = replay_into(meshcat.Visualizer(window=StaticWindow()), recording, 30.0, play=False)
    assert animation.clips  # every drawn body was given its frames

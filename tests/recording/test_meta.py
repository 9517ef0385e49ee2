"""`RecordingMeta`: the recording's `meta` object, made in one place, written and read back key for key."""

from __future__ import annotations

import json

import pytest

from cosmos_lang import compile_source
from cosmos_lang.errors import RecordingError
from cosmos_lang.recording.meta import RecordingMeta, RunStamp

PROGRAM = """tool peg
obstacle post cylinder radius 20 mm length 200 mm at trans(-400 mm, 0 mm, 300 mm) influence 30 mm
fixture table box size(300 mm, 300 mm, 40 mm) at trans(550 mm, -150 mm, 150 mm)
move by trans(0 mm, 0 mm, 10 mm)
"""
KEYS = ["cosmos_version", "program", "source", "include_sources", "plan", "obstacle_names", "fixture_names",
        "servo_rate_hz", "parameter_rate_hz", "status", "message", "traceback", "summary"]  # docs/recording.md


@pytest.fixture(scope="module")
def meta() -> RecordingMeta:
    plan = compile_source(PROGRAM, "m.cos")
    return RecordingMeta.of(plan, cosmos_version="9.9", status="success", message="done", traceback=None,
                            summary={"segments": [], "expectations": []}, run=RunStamp("2026-12-17T10:00:00.000+00:00", 42, "h"))


def test_the_meta_of_a_plan_names_its_program_scene_and_rates(meta):
    data = meta.to_dict()
    assert list(data) == [*KEYS, "run"]
    assert (data["program"], data["obstacle_names"], data["fixture_names"]) == ("m.cos", ["post"], ["table"])
    assert (data["servo_rate_hz"], data["parameter_rate_hz"]) == (1000.0, 250.0)
    assert data["plan"] == meta.plan.to_dict() and data["run"] == {"started_utc": "2026-12-17T10:00:00.000+00:00", "pid": 42, "host": "h"}
    assert "run" not in RecordingMeta.of(meta.plan, cosmos_version="9.9", status="failed", message="", traceback=None,
                                         summary={}).to_dict()  # a REPL session's recording has no stamp


def test_the_meta_read_back_from_its_json_is_the_meta(meta):
    stored = json.loads(json.dumps(meta.to_dict()))
    again = RecordingMeta.from_dict(stored)
    assert again == meta and again.to_dict() == stored


def test_a_meta_without_a_key_is_a_recording_error(meta):
    data = meta.to_dict()
    del data["servo_rate_hz"], data["status"]
    with pytest.raises(RecordingError, match="lacks servo_rate_hz, status"):
        RecordingMeta.from_dict(data)

"""The plan's JSON form read back: `Plan.from_dict` gives the plan `to_dict` wrote, and refuses what is no plan."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from cosmos_lang import compile_file
from cosmos_lang.errors import PlanFormatError
from cosmos_lang.lang import plan
from cosmos_lang.lang.plan import Plan

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((ROOT / "programs").glob("*.cos")) + sorted((Path(__file__).parent / "samples").glob("*.cos")) + [
    ROOT / "tests" / "recording" / "fixtures" / "every_kind.cos"]


@pytest.fixture(scope="module")
def every_kind() -> Plan:
    return compile_file(ROOT / "tests" / "recording" / "fixtures" / "every_kind.cos")


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_a_plan_read_back_from_its_json_is_the_plan_and_writes_the_same_json(path):
    original = compile_file(path)
    text = original.to_json()
    again = Plan.from_dict(json.loads(text))
    assert again == original  # every value, poses bit for bit
    assert again.to_json() == text


def test_every_kind_of_instruction_target_and_reading_comes_back_as_its_class(every_kind):
    again = Plan.from_dict(json.loads(every_kind.to_json()))
    kinds = {type(i).__name__ for i in again.instructions}
    assert kinds == {"Segment", "Capture", "Branch", "Jump", "Print", "Expect", "Halt"}
    targets = {type(s.target).__name__ for s in again.segments()}
    assert targets == {"PoseTarget", "RelativeTarget", "CapturedTarget", "JointTarget", "NoneType"}
    printed = next(i for i in again.instructions if isinstance(i, plan.Print))
    assert [type(x).__name__ for x in printed.items] == [
        "str", "CapturedTarget", "WrenchValue", "WrenchValue", "PositionValue", "DistanceValue", "ClearanceValue",
        "PrintCondition"]
    assert isinstance(printed.items[5].target, plan.ObstacleTarget)
    assert {type(o.motion).__name__ for o in again.obstacles} == {"Waypoints", "ConstantVelocity", "NoneType"}
    assert [s.timeout_s for s in again.segments()] == [None] * 5 + [0.1, 0.1, 0.05, None]
    [compliance] = [s.compliance for s in again.segments() if s.compliance is not None]
    assert compliance.max_deviation[:5] == (float("inf"),) * 5  # written as the string "inf", read as the float
    assert compliance.max_deviation[5] == pytest.approx(0.0872664626)  # rz deviation 5 deg


def _data(p: Plan) -> dict:
    return json.loads(p.to_json())


def test_a_missing_field_without_a_default_is_an_error_naming_where(every_kind):
    data = _data(every_kind)
    del data["instructions"][2]["limits"]
    with pytest.raises(PlanFormatError, match="Segment without its `limits`") as caught:
        Plan.from_dict(data)
    assert caught.value.where == "plan.instructions[2]" and "older COSMOS" in caught.value.hint


def test_a_missing_field_with_a_default_takes_it_and_an_unknown_field_is_ignored(every_kind):
    data = _data(every_kind)
    del data["controller"]["joint_limit_avoidance"]  # a field added after some recordings were written
    data["controller"]["a_field_of_a_newer_version"] = 3
    assert Plan.from_dict(data) == every_kind


@pytest.mark.parametrize("change, message", [
    (lambda d: d["instructions"][0].update(type="Teleport"), "expected one of"),
    (lambda d: d["instructions"][0].update(kind="hover"), "'hover' is not a SegmentKind"),
    (lambda d: d["instructions"][0].update(timeout_s="soon"), "expected a number, found 'soon'"),
    (lambda d: d["instructions"][0]["span"].update(line="3"), "expected int"),
    (lambda d: d["tool"].update(options=[["length"]]), "expected 2 items"),
    (lambda d: d["instructions"][0]["target"].update(pose={"position_m": [0, 0]}), "expected a pose"),
    (lambda d: d["instructions"][0]["limits"].update(v_max_m_s=-1.0), "not a valid MotionLimits"),
])
def test_what_is_no_plan_is_a_plan_format_error(every_kind, change, message):
    data = copy.deepcopy(_data(every_kind))
    change(data)
    with pytest.raises(PlanFormatError, match=message) as caught:
        Plan.from_dict(data)
    assert caught.value.where.startswith("plan")

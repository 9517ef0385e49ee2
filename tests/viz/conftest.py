"""Shared plans and a tiny recording for the visualisation tests."""

from __future__ import annotations

import pytest

from cosmos_lang import compile_source
from cosmos_lang.runtime.api import run_plan

# every primitive, a composition, a moving obstacle, a fixture, pose / joint targets and a compliant motion
SCENE_PROGRAM = """\
tool probe
start at qdown
obstacle box1 box size(100 mm, 200 mm, 300 mm) at trans(500 mm, 350 mm, 150 mm) * rotz(30 deg)
obstacle post cylinder radius 50 mm length 300 mm at trans(500 mm, -350 mm, 150 mm) influence 70 mm
obstacle cone1 cone radius 50 mm height 200 mm at trans(-500 mm, 300 mm, 100 mm)
obstacle ball sphere radius 50 mm at trans(-500 mm, -300 mm, 500 mm) moving velocity (0 mm/s, 50 mm/s, 0 mm/s)
obstacle lamp {
    box size(100 mm, 100 mm, 20 mm)
    cylinder radius 10 mm length 200 mm at trans(0 mm, 0 mm, 110 mm)
} at trans(0 mm, -600 mm, 10 mm)
fixture table box size(800 mm, 800 mm, 20 mm) at trans(600 mm, 0 mm, -10 mm)
frame down = rotx(180 deg)
move to trans(550 mm, -150 mm, 300 mm) * down speed 200 mm/s
move joints to qn
"""

# a short run: a move and a dwell (about 0.4 s of simulated time)
TINY_PROGRAM = """\
tool peg
start at qdown
move by trans(0 mm, 0 mm, 20 mm) in world speed 200 mm/s
"""


@pytest.fixture(scope="session")
def scene_plan():
    return compile_source(SCENE_PROGRAM, "scene.cos")


@pytest.fixture(scope="session")
def tiny_recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("viz") / "tiny.npz"
    result, recording = run_plan(compile_source(TINY_PROGRAM, "tiny.cos"), record=path)
    assert result.status == "success", result.message
    return path, recording

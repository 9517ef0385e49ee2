"""A run of an arm of 7 joints (the Panda): its recording's round trip and the page (its body poses: test_geometry.py)."""

from __future__ import annotations

import numpy as np

from cosmos_lang import compile_source
from cosmos_lang.recording.recording import load_recording
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.viz.replay import export_html

PROGRAM = """robot panda
tool hand
start at ready
here home
move to home * trans(0 mm, 50 mm, 0 mm) speed 100 mm/s
expect distance to (home * trans(0 mm, 50 mm, 0 mm)) < 2 mm
"""


def test_a_panda_run_records_seven_joints_reads_back_and_replays_as_a_page(tmp_path):
    result, recording = run_plan(compile_source(PROGRAM, "panda.cos"), record=tmp_path / "panda.npz")
    assert result.ok, result.message
    again = load_recording(tmp_path / "panda.npz")
    assert again.channels["q_rad"].shape[1] == 7 and again.meta["plan"]["robot"]["name"] == "panda"
    np.testing.assert_array_equal(again.channels["q_rad"], recording.channels["q_rad"])
    page = export_html(again, tmp_path / "panda.html")
    text = page.read_text(encoding="utf-8")
    assert "<html" in text.lower() and len(text) > 10_000

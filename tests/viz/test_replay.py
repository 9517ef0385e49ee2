"""A recording as a Meshcat animation: frames at the chosen rate, and one self-contained HTML page."""

from __future__ import annotations

import base64
import re

import meshcat
import numpy as np
import pytest
import umsgpack

from cosmos_lang.errors import RecordingError
from cosmos_lang.recording.recording import Recording
from cosmos_lang.viz.geometry import body_poses
from cosmos_lang.viz.replay import export_html, frame_ticks, replay_into
from cosmos_lang.viz.windows import StaticWindow

XML_NAMESPACES = {"http://www.w3.org/1999/xhtml"}  # names, not fetched: the only URLs the viewer's script holds


def test_frames_are_every_1_over_fps_and_show_the_last_tick_at_or_before_them():
    time_s = np.arange(1001) * 1e-3  # 1 s at 1 kHz
    ticks = frame_ticks(time_s, 30.0)
    assert len(ticks) == 31  # 0, 1/30, ..., 30/30 s
    frame_times = np.arange(31) / 30.0
    assert np.all(time_s[ticks] <= frame_times + 1e-9) and np.all(frame_times - time_s[ticks] < 1e-3)
    assert ticks[0] == 0 and ticks[-1] == 1000
    assert len(frame_ticks(time_s[:10], 30.0)) == 1  # shorter than a frame: one frame
    with pytest.raises(ValueError, match="> 0"):
        frame_ticks(time_s, 0.0)
    with pytest.raises(RecordingError, match="no ticks"):
        frame_ticks(time_s[:0], 30.0)


def test_the_animation_has_a_frame_per_30th_of_a_second_posing_the_arm(tiny_recording):
    _, recording = tiny_recording
    vis = meshcat.Visualizer(window=StaticWindow())
    animation = replay_into(vis, recording, 30.0)
    duration = recording.time_s[-1] - recording.time_s[0]
    clips = {path.lower(): clip for path, clip in animation.clips.items()}
    link3 = clips["/meshcat/cosmos/link3"]
    frames = link3.tracks["position"].frames
    assert link3.fps == 30.0 and frames == list(range(int(np.floor(duration * 30.0 + 1e-9)) + 1))
    last = frame_ticks(recording.time_s, 30.0)[-1]
    expected = body_poses(recording_params(), recording.q_rad[last])["link3"][:3, 3]
    np.testing.assert_allclose(link3.tracks["position"].values[-1], expected, atol=1e-12)
    assert {"/meshcat/cosmos/tool", "/meshcat/cosmos/force", "/meshcat/cosmos/setpoint"} <= set(clips)


def recording_params():
    from cosmos_lang.robot.params import load_arm_params

    return load_arm_params()


def test_the_html_page_is_self_contained_and_holds_the_animation(tiny_recording, tmp_path):
    _, recording = tiny_recording
    page = export_html(recording, tmp_path / "r.html").read_text()
    assert len(page) < 3_000_000
    scripts = re.findall(r"<script[^>]*>", page)
    assert scripts and all("src" not in tag for tag in scripts)  # the viewer is inlined
    assert set(re.findall(r"https?://[^\s\"'<>)]+", page)) <= XML_NAMESPACES
    assert "MeshCat.Viewer" in page and 'fetch("data:application/octet-binary;base64,' in page
    commands = [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'base64,([A-Za-z0-9+/=]+)"', page)]
    [animation] = [c for c in commands if c["type"] == "set_animation"]
    assert animation["options"]["play"] is False and len(animation["animations"]) >= 10


def test_a_recording_without_a_plan_cannot_be_replayed(tiny_recording):
    _, recording = tiny_recording
    bare = Recording(recording.channels, recording.events, recording.expectations, {"status": "success"})
    with pytest.raises(RecordingError, match="no plan"):
        replay_into(meshcat.Visualizer(window=StaticWindow()), bare)

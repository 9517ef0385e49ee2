"""A recording as a Meshcat animation (play, pause, scrub), live or as one self-contained HTML page."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosmos_lang.errors import PlanFormatError, RecordingError
from cosmos_lang.lang.plan import Plan
from cosmos_lang.recording.recording import Recording
from cosmos_lang.viz.geometry import recording_row, scene_view, state_from_row
from cosmos_lang.viz.meshcat_scene import (
    draw_scene,
    draw_trail,
    place_state,
    set_camera,
)

DEFAULT_FPS = 30.0
STATE_CHANNELS = ("q_rad", "position_m", "rotation", "desired_position_m", "desired_rotation", "wrench_world",
                  "instruction", "obstacle_position_m", "obstacle_quat_wxyz")


def frame_ticks(time_s: np.ndarray, fps: float) -> np.ndarray:
    """The tick shown at each animation frame: frame k at time_s[0] + k / fps, the last tick at or before it."""
    if not fps > 0:
        raise ValueError(f"the frame rate must be > 0, got {fps}")
    time_s = np.asarray(time_s, dtype=float)
    if len(time_s) == 0:
        raise RecordingError("the recording has no ticks: nothing to replay")
    duration = time_s[-1] - time_s[0]
    frames = np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps + time_s[0]
    return np.clip(np.searchsorted(time_s, frames + 1e-9, side="right") - 1, 0, len(time_s) - 1)


def recorded_plan(recording: Recording) -> Plan:
    """The plan the recording's run executed (its `meta["plan"]`); a `RecordingError` if it has none it can read."""
    stored = recording.meta.get("plan")
    if not isinstance(stored, dict):
        raise RecordingError("the recording has no plan in its meta: it cannot be replayed",
                             hint="record it again with this version of cosmos")
    try:
        return Plan.from_dict(stored)
    except PlanFormatError as exc:
        where = f" (at {exc.where})" if exc.where else ""
        raise RecordingError(f"its plan cannot be read back{where}: {exc.message}", hint=exc.hint or
                             "the recording was written by another version of COSMOS; record the run again") from None


def replay_into(vis, recording: Recording, fps: float = DEFAULT_FPS, *, play: bool = True):
    """Draw the recording's scene into `vis` and give it the run as an animation; returns the Animation."""
    from meshcat.animation import Animation

    view = scene_view(recorded_plan(recording))
    channels = {name: recording.channels[name] for name in STATE_CHANNELS if name in recording.channels}
    ticks = frame_ticks(recording.channels["time_s"], fps)
    set_camera(vis)
    draw_scene(vis, view)
    draw_trail(vis, channels["position_m"][:: max(1, len(recording.channels["time_s"]) // 4000)])
    place_state(vis, state_from_row(view, recording_row(channels, 0)))
    animation = Animation(default_framerate=fps)
    for frame, tick in enumerate(ticks):
        with animation.at_frame(vis, frame) as frame_vis:
            place_state(frame_vis, state_from_row(view, recording_row(channels, int(tick))))
    vis.set_animation(animation, play=play, repetitions=1)
    return animation


def export_html(recording: Recording, path: str | Path, fps: float = DEFAULT_FPS) -> Path:
    """Write the replay as one HTML file that needs no server and no network."""
    import meshcat

    from cosmos_lang.viz.windows import StaticWindow

    vis = meshcat.Visualizer(window=StaticWindow())
    replay_into(vis, recording, fps, play=False)
    path = Path(path)
    path.write_text(vis.static_html(), encoding="utf-8")
    return path

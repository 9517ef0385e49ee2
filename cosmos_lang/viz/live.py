"""`LiveView`: a Meshcat view of a running (or interactive) arm, served on 127.0.0.1.

The runtime calls `tick(t_s, recorder)` every servo tick (1 kHz); the view
redraws at most `DRAW_RATE_HZ` times per wall-clock second from the
recorder's latest row, so drawing costs the control loop next to nothing.
If the server stops answering, the view says so once and goes quiet: a lost
view never stops a run.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from cosmos_lang.lang.plan import Plan
from cosmos_lang.viz.errors import VizError
from cosmos_lang.viz.geometry import (
    SceneView,
    body_poses,
    initial_state,
    scene_view,
    state_from_row,
)
from cosmos_lang.viz.meshcat_scene import (
    ROOT,
    draw_scene,
    draw_trail,
    place,
    place_state,
    set_camera,
)

DRAW_RATE_HZ = 30.0
TRAIL_EVERY = 5  # redraw the trail line every 5th frame (it is re-sent whole)
TRAIL_MAX_POINTS = 5000


class LiveView:
    """A live Meshcat scene: `start()`, `show_plan(plan)`, then `tick` as a run observer; `close()` at the end."""

    def __init__(self, vis, window):
        self._vis, self._window = vis, window
        self.url: str = window.web_url
        self._view: SceneView | None = None
        self._trail: list[np.ndarray] = []
        self._next_draw_s = -np.inf
        self._frames = 0
        self._lost = False

    @classmethod
    def start(cls, *, port: int | None = None) -> LiveView:
        """Start a Meshcat server bound to 127.0.0.1 (web `port`, default the first free from 7000).

        Raises `VizError` if meshcat is not installed or the server cannot start.
        """
        try:
            import meshcat
        except ImportError as exc:
            raise VizError(f"the live view needs the meshcat package ({exc})", hint="pip install meshcat") from None
        from cosmos_lang.viz.windows import ServerWindow

        window = ServerWindow(port=port)
        view = cls(meshcat.Visualizer(window=window), window)
        try:
            set_camera(view._vis)
        except BaseException:  # VizError, or a signal: no server is left behind
            window.close()
            raise
        return view

    @property
    def visualizer(self):
        """The meshcat `Visualizer` of this view (to draw more into it, e.g. a replay)."""
        return self._vis

    def show_plan(self, plan: Plan) -> None:
        """(Re)draw the scene of `plan`: the arm at its start, obstacles, fixtures, goals."""
        self._view = scene_view(plan)
        self._trail = []
        self._guarded(lambda: (draw_scene(self._vis, self._view), place_state(self._vis, initial_state(self._view))))

    def tick(self, t_s: float, recorder) -> None:
        """The run observer: redraw from `recorder.latest()` if 1/DRAW_RATE_HZ of wall time has passed."""
        now = time.monotonic()
        if self._lost or self._view is None or now < self._next_draw_s:
            return
        # on a fixed grid of wall time (so the rate is DRAW_RATE_HZ, not less), skipping frames when late
        self._next_draw_s = max(self._next_draw_s + 1.0 / DRAW_RATE_HZ, now)
        row = recorder.latest()
        if row is None:
            return
        state = state_from_row(self._view, row)
        self._trail.append(state.tool_point[:3, 3].copy())
        del self._trail[:-TRAIL_MAX_POINTS]
        self._frames += 1
        self._guarded(lambda: self._draw(state))

    def _draw(self, state) -> None:
        place_state(self._vis, state)
        if self._frames % TRAIL_EVERY == 0:
            draw_trail(self._vis, self._trail)

    def show_q(self, q_rad) -> None:
        """Pose the arm at joint angles `q_rad` (the rest of the scene stays)."""
        if self._view is None:
            raise VizError("show_q before show_plan: the view has no scene yet")
        poses = body_poses(self._view.params, q_rad)
        self._guarded(lambda: [place(self._vis[ROOT][name], T) for name, T in poses.items()])

    def wait_for_browser(self, timeout_s: float, poll_s: float = 0.1) -> bool:
        """Wait until a browser page is connected (True) or `timeout_s` has passed (False)."""
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                if self._window is not None and self._window.clients() > 0:
                    return True
            except VizError:
                return False
            if time.monotonic() >= deadline:
                return False
            time.sleep(poll_s)

    def static_html(self) -> str:
        """The scene as it is now, as a standalone page."""
        return self._window.get_scene()

    def close(self) -> None:
        """Stop the server (idempotent)."""
        if self._window is not None:
            self._window.close()
            self._window = None
            self._lost = True

    def _guarded(self, draw) -> None:
        if self._lost:
            return
        try:
            draw()
        except VizError as exc:
            self._lost = True
            print(f"cosmos: the live view stopped: {exc}; going on without it", file=sys.stderr)

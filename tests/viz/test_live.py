"""The live view: a Meshcat server on 127.0.0.1 only, throttled drawing, and failures that do not stop a run."""

from __future__ import annotations

import socket
import urllib.request

import numpy as np
import psutil
import pytest

from cosmos_lang.viz import live as live_module
from cosmos_lang.viz import windows
from cosmos_lang.viz.errors import VizError
from cosmos_lang.viz.live import DRAW_RATE_HZ, LiveView


@pytest.fixture()
def view(scene_plan):
    view = LiveView.start()
    view.show_plan(scene_plan)
    yield view
    view.close()


def listening(pid: int) -> set[tuple[str, int]]:
    return {(c.laddr.ip, c.laddr.port) for c in psutil.Process(pid).net_connections(kind="inet") if c.status == "LISTEN"}


def other_addresses() -> list[str]:
    """This machine's non-loopback IPv4 addresses (none in a bare container)."""
    return [a.address for addrs in psutil.net_if_addrs().values() for a in addrs
            if a.family == socket.AF_INET and not a.address.startswith("127.")]


def test_the_server_listens_on_127_0_0_1_only_and_serves_the_viewer(view):
    assert view.url.startswith("http://127.0.0.1:") and view.url.endswith("/static/")
    port = int(view.url.split(":")[2].split("/")[0])
    sockets = listening(view._window.server_proc.pid)
    assert (("127.0.0.1", port) in sockets) and len(sockets) == 2  # the web page and the ZeroMQ socket
    assert {ip for ip, _ in sockets} == {"127.0.0.1"}
    for address in other_addresses():
        with pytest.raises(OSError):
            socket.create_connection((address, port), timeout=1.0).close()
    with urllib.request.urlopen(view.url, timeout=5) as page:
        assert b"meshcat" in page.read().lower()


def test_the_live_scene_is_the_plans_and_close_ends_the_server(view):
    html = view.static_html()
    assert "MeshCat.Viewer" in html and html.count("fetch(") > 50
    view.show_q(np.zeros(6))
    pid = view._window.server_proc.pid
    view.close()
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    view.close()  # twice is fine


def test_a_port_in_use_is_a_clear_viz_error():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(VizError, match="did not start") as error:
            LiveView.start(port=port)
    assert "port" in str(error.value)


class FakeRecorder:
    def __init__(self, row):
        self.row, self.calls = row, 0

    def latest(self):
        self.calls += 1
        return self.row


def a_row(plan) -> dict:
    k = len(plan.obstacles)
    return {"q_rad": np.array(plan.start_q_rad), "position_m": np.array([0.5, 0.0, 0.3]), "rotation": np.eye(3),
            "desired_position_m": np.array([0.5, 0.0, 0.3]), "desired_rotation": np.eye(3),
            "wrench_world": np.zeros(6), "instruction": np.int32(0),
            "obstacle_position_m": np.zeros((k, 3)), "obstacle_quat_wxyz": np.tile([1.0, 0, 0, 0], (k, 1))}


def test_ticks_are_drawn_at_30_hz_of_wall_time(view, scene_plan, monkeypatch):
    clock = iter(np.arange(0.0, 10.0, 1e-3))  # a servo tick per millisecond of wall time (real time)
    monkeypatch.setattr(live_module.time, "monotonic", lambda: next(clock))
    recorder = FakeRecorder(a_row(scene_plan))
    for k in range(2000):  # 2 s
        view.tick(k * 1e-3, recorder)
    assert recorder.calls in (int(2.0 * DRAW_RATE_HZ), int(2.0 * DRAW_RATE_HZ) + 1)


def test_a_server_that_dies_is_reported_once_and_the_run_goes_on(scene_plan, monkeypatch, capsys):
    monkeypatch.setattr(windows, "REPLY_TIMEOUT_MS", 200)
    view = LiveView.start()
    try:
        view.show_plan(scene_plan)
        view._window.server_proc.kill()
        view._window.server_proc.wait()
        recorder = FakeRecorder(a_row(scene_plan))
        for _ in range(3):
            view._next_draw_s = -np.inf  # each tick draws
            view.tick(0.0, recorder)
        err = capsys.readouterr().err
        assert err.count("the live view stopped") == 1 and "going on without it" in err
    finally:
        view.close()


def test_a_run_can_wait_for_the_first_browser_page(view):
    import asyncio

    import tornado.websocket

    assert view.wait_for_browser(0.2) is False  # nobody has opened the page

    async def open_page() -> bool:
        page = await tornado.websocket.websocket_connect(view.url.replace("http://", "ws://").replace("/static/", "/"))
        try:  # the page's websocket is what the server counts; wait in a thread, as a run does
            return await asyncio.get_running_loop().run_in_executor(None, view.wait_for_browser, 5.0)
        finally:
            page.close()

    assert asyncio.run(open_page()) is True

"""`cosmos replay` and `cosmos run --viz / --speed`: exit codes, messages, the HTML page, headless fallback, Ctrl-C."""

from __future__ import annotations

import signal
import socket
import time
import urllib.request
import zipfile
from pathlib import Path

import psutil
import pytest

from cosmos_lang import load_recording
from cosmos_lang.cli.main import main
from cosmos_lang.viz import live
from cosmos_lang.viz.errors import VizError

SHORT = "tool peg\nstart at qdown\nmove by trans(0 mm, 0 mm, 20 mm) in world speed 200 mm/s\n"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("replay")
    (folder / "short.cos").write_text(SHORT)
    assert main(["run", str(folder / "short.cos"), "-q", "--record", str(folder / "short.npz")]) == 0
    return folder / "short.npz"


def test_replay_html_writes_one_page_and_exits_0(capsys, recorded, tmp_path):
    code, out, err = run(capsys, "replay", str(recorded), "--html", str(tmp_path / "r.html"), "--fps", "10")
    assert code == 0, err
    page = (tmp_path / "r.html").read_text()
    assert f"replay: {tmp_path / 'r.html'}" in out and page.startswith("<!DOCTYPE html>") and "<script src" not in page


def test_a_corrupt_or_missing_recording_is_a_clear_error_exit_2(capsys, tmp_path):
    (tmp_path / "x.npz").write_bytes(b"PK\x03\x04broken")
    code, _, err = run(capsys, "replay", str(tmp_path / "x.npz"), "--html", str(tmp_path / "x.html"))
    assert code == 2 and "cosmos replay: error:" in err and "x.npz" in err and "Traceback" not in err
    assert not (tmp_path / "x.html").exists()
    code, _, err = run(capsys, "replay", str(tmp_path / "none.npz"))
    assert code == 2 and "none.npz" in err
    assert run(capsys, "replay", str(tmp_path / "x.npz"), "--fps", "0")[0] == 2


def test_help_explains_html_the_loopback_binding_and_ctrl_c(capsys):
    with pytest.raises(SystemExit) as done:
        main(["replay", "--help"])
    out = capsys.readouterr().out
    assert done.value.code == 0
    for words in ("--html", "self-contained", "127.0.0.1", "Ctrl-C", "scrub", "exit codes"):
        assert words in out, words


def test_replay_serves_on_127_0_0_1_and_no_wait_exits_0(capsys, recorded):
    code, out, err = run(capsys, "replay", str(recorded), "--no-wait")
    assert code == 0, err
    assert "http://127.0.0.1:" in out


def test_a_port_in_use_for_replay_is_exit_2_with_the_reason(capsys, recorded):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        code, _, err = run(capsys, "replay", str(recorded), "--no-wait", "--port", str(busy.getsockname()[1]))
    assert code == 2 and "Address already in use" in err and "hint:" in err


def test_run_with_viz_shows_the_url_and_without_meshcat_runs_headless(capsys, tmp_path, monkeypatch):
    program = tmp_path / "s.cos"
    program.write_text(SHORT)
    code, out, err = run(capsys, "run", str(program), "--viz", "--speed", "20", "-q", "--record", str(tmp_path / "a.npz"))
    assert code == 0, err
    assert "Meshcat live view: http://127.0.0.1:" in out
    servers = [p for p in psutil.Process().children(recursive=True) if "cosmos_lang.viz.windows" in " ".join(p.cmdline())]
    assert not servers  # the run closed its server

    def no_server(cls, **_):
        raise VizError("the Meshcat server did not start: error: OSError: [Errno 98] Address already in use")

    monkeypatch.setattr(live.LiveView, "start", classmethod(no_server))
    code, out, err = run(capsys, "run", str(program), "--viz", "--speed", "20", "-q", "--record", str(tmp_path / "b.npz"))
    assert code == 0 and "the live view is off" in err and "Address already in use" in err and "running headless" in err
    assert load_recording(tmp_path / "b.npz").meta["status"] == "success"


class VirtualClock:
    """A wall clock that moves only when the run sleeps: the pacing is checked without timing the machine."""

    def __init__(self):
        self.now_s = 0.0

    def perf_counter(self) -> float:
        return self.now_s

    def sleep(self, seconds: float) -> None:
        assert seconds > 0
        self.now_s += seconds


@pytest.mark.parametrize("speed", [1.0, 4.0])
def test_speed_paces_the_run_and_must_be_positive(capsys, tmp_path, monkeypatch, speed):
    from cosmos_lang.runtime import segment_runner

    clock = VirtualClock()
    monkeypatch.setattr(segment_runner, "time", clock)
    program = tmp_path / "w.cos"
    program.write_text("wait 200 ms\n")
    assert run(capsys, "run", str(program), "--speed", f"{speed:g}", "-q", "--record", str(tmp_path / "r.npz"))[0] == 0
    ticks = load_recording(tmp_path / "r.npz").time_s
    # every tick after the first waits until the wall clock is where the simulated time says: (t - t0) / speed
    assert clock.now_s == pytest.approx((ticks[-1] - ticks[0]) / speed, abs=1e-9)
    assert ticks[-1] - ticks[0] > 0.2  # the 200 ms wait (and the 50 ms settle) were paced
    assert run(capsys, "run", str(program), "--speed", "0", "--no-record")[0] == 2
    assert run(capsys, "run", str(program), "--speed", "-1", "--no-record")[0] == 2


LONG = "tool peg\nstart at qdown\nwait 60 s\n"


def _server_of(pid: int) -> psutil.Process:
    [server] = [p for p in psutil.Process(pid).children() if "cosmos_lang.viz.windows" in " ".join(p.cmdline())]
    return server


def _wait_gone(process: psutil.Process, timeout_s: float = 120.0) -> None:
    """Until `process` has exited (a zombie counts: it holds no port), or fail after `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    while process.is_running() and process.status() != psutil.STATUS_ZOMBIE:
        assert time.monotonic() < deadline, f"the Meshcat server {process.pid} outlived its parent"
        try:
            process.wait(timeout=1.0)
        except psutil.TimeoutExpired:
            pass


def _listening_pids(port: int) -> set[int]:
    """The processes with a socket listening on `port` (another test's server may take the port once it is free:
    what matters is that the dead server's process holds it no more)."""
    return {c.pid for c in psutil.net_connections(kind="tcp") if c.laddr and c.laddr.port == port and c.status == psutil.CONN_LISTEN}


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["SIGINT", "SIGTERM", "SIGKILL"])
def test_a_signal_to_a_run_with_a_live_view_takes_its_meshcat_server_with_it(cosmos_child, tmp_path, signum):
    (tmp_path / "long.cos").write_text(LONG)
    child = cosmos_child("run", tmp_path / "long.cos", "--viz", "--record", tmp_path / "r.npz")
    port = int(child.wait_for(r"Meshcat live view: http://127\.0\.0\.1:(\d+)/").group(1))
    child.wait_for(r"line 3: wait 60 s")  # compiled, the view up, holding its 60 s wait
    server = _server_of(child.pid)
    child.send_signal(signum)
    code, out, err = child.finish()
    _wait_gone(server)
    assert not {server.pid, child.pid} & _listening_pids(port)
    if signum == signal.SIGKILL:  # no handler runs: the server saw its stdin close and went
        assert code == -signal.SIGKILL
        return
    assert code == 130, (out, err)
    assert "INTERRUPTED" in out and "Traceback" not in err
    assert load_recording(tmp_path / "r.npz").meta["status"] == "interrupted"


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_replay_serves_until_a_signal_on_the_port_it_prints(cosmos_child, recorded, signum):
    child = cosmos_child("replay", recorded, "--port", "0")  # 0: any free port; the URL names the real one
    url = child.wait_for(r"Meshcat replay of .*: (http://127\.0\.0\.1:(\d+)/static/)")
    assert int(url.group(2)) > 0
    child.wait_for(r"serving on 127\.0\.0\.1 only; Ctrl-C to stop")
    with urllib.request.urlopen(url.group(1), timeout=60) as page:  # it is there, serving
        assert page.status == 200 and b"meshcat" in page.read().lower()
    server = _server_of(child.pid)
    child.send_signal(signum)
    code, out, err = child.finish()
    assert code == 0, (out, err)
    _wait_gone(server)


def test_a_port_out_of_range_is_refused(capsys, recorded):
    with pytest.raises(SystemExit) as done:
        main(["replay", str(recorded), "--port", "99999", "--no-wait"])
    err = capsys.readouterr().err
    assert done.value.code == 2 and "99999 is not a port: give 1-65535, or 0 for any free one" in err
    assert "usage: cosmos replay" in err


def test_html_to_an_unwritable_place_is_one_line_exit_2(capsys, recorded, tmp_path):
    (tmp_path / "file").write_text("")
    code, _, err = run(capsys, "replay", str(recorded), "--html", str(tmp_path / "file" / "r.html"))
    assert code == 2 and "is a file, not a folder" in err and "Traceback" not in err
    code, _, err = run(capsys, "replay", str(recorded), "--html", "/sys/r.html")
    assert code == 2 and "cannot write in /sys" in err and len(err.strip().splitlines()) == 1


def test_a_recording_damaged_inside_a_member_or_not_one_is_one_line_exit_2(capsys, recorded, tmp_path):
    data = bytearray(recorded.read_bytes())
    with zipfile.ZipFile(recorded) as archive:
        member = archive.getinfo("q_rad.npy")
    start = member.header_offset + 30 + len(member.filename) + len(member.extra)  # its compressed bytes
    data[start + 100 : start + 200] = bytes(b ^ 0xFF for b in data[start + 100 : start + 200])
    (tmp_path / "damaged.npz").write_bytes(bytes(data))
    (tmp_path / "notes.npz").write_text("a text file renamed\n")
    for name, words in (("damaged.npz", "damaged"), ("notes.npz", "not a COSMOS recording")):
        code, _, err = run(capsys, "replay", str(tmp_path / name), "--html", str(tmp_path / "x.html"))
        assert code == 2 and words in err and "Traceback" not in err and "pickle" not in err, err

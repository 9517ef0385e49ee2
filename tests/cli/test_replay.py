"""`cosmos replay` and `cosmos run --viz / --speed`: exit codes, messages, the HTML page, headless fallback, Ctrl-C."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from cosmos_lang import load_recording
from cosmos_lang.cli.main import main
from cosmos_lang.viz import live
from cosmos_lang.viz.errors import VizError

SHORT = "tool peg\nstart at qdown\nmove by trans(0 mm, 0 mm, 20 mm) in world speed 200 mm/s\n"
# a child of pytest may inherit SIGINT ignored: restore Python's handler first (as tests/cli/test_run.py)
CHILD = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); sys.argv[0] = 'cosmos'; "
         "from cosmos_lang.cli.main import main; raise SystemExit(main())")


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


def test_speed_paces_the_run_and_must_be_positive(capsys, tmp_path):
    program = tmp_path / "w.cos"
    program.write_text("wait 200 ms\n")
    start = time.monotonic()
    assert run(capsys, "run", str(program), "--speed", "1", "-q", "--no-record")[0] == 0
    assert time.monotonic() - start >= 0.25 * 0.95  # 50 ms of settling + the 200 ms wait, in real time
    assert run(capsys, "run", str(program), "--speed", "0", "--no-record")[0] == 2
    assert run(capsys, "run", str(program), "--speed", "-1", "--no-record")[0] == 2


@pytest.mark.slow
def test_ctrl_c_still_stops_a_run_with_a_live_view_and_replay_waits_for_ctrl_c(tmp_path, recorded):
    program = tmp_path / "long.cos"
    program.write_text("tool peg\nstart at qdown\nwait 60 s\n")
    child = subprocess.Popen([sys.executable, "-c", CHILD, "run", str(program), "--viz", "--record", str(tmp_path / "r.npz")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6.0)  # compiled, the view up, holding its 60 s wait
    assert child.poll() is None
    server = [p for p in psutil.Process(child.pid).children() if "cosmos_lang.viz.windows" in " ".join(p.cmdline())]
    assert len(server) == 1
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    assert child.returncode == 130, (out, err)
    assert "Meshcat live view: http://127.0.0.1:" in out and "INTERRUPTED" in out and "Traceback" not in err
    assert not server[0].is_running() or server[0].status() == psutil.STATUS_ZOMBIE
    assert load_recording(tmp_path / "r.npz").meta["status"] == "interrupted"

    child = subprocess.Popen([sys.executable, "-c", CHILD, "replay", str(recorded)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert "http://127.0.0.1:" in child.stdout.readline()
    time.sleep(1.0)
    assert child.poll() is None  # serving until Ctrl-C
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert child.returncode == 0, (out, err)

"""`cosmos run` and `cosmos plot`: exit codes, summary, JSON, recordings, plots, Ctrl-C."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosmos_lang import load_recording
from cosmos_lang.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
FIRST = ROOT / "programs" / "01_first_move.cos"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_a_program_runs_with_a_summary_a_recording_json_and_a_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "run", str(FIRST), "--record", str(tmp_path / "r.npz"), "--json", str(tmp_path / "s.json"),
                       "--plot", str(tmp_path / "p.png"))
    assert code == 0, out
    for word in ("segments", "reached", "expectations", "real time", f"{FIRST}: ok"):
        assert word in out
    recording = load_recording(tmp_path / "r.npz")
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["status"] == "success" and len(summary["segments"]) == 4 == len(set(recording.instruction) - {-1})
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, _ = run(capsys, "plot", str(tmp_path / "r.npz"), "-o", str(tmp_path / "again.svg"))
    assert code == 0 and (tmp_path / "again.svg").read_text().lstrip().startswith("<?xml")


def test_the_default_recording_goes_to_a_runs_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    code, out, _ = run(capsys, "run", str(program), "-q")
    assert code == 0
    [path] = list((tmp_path / "runs").glob("w-*.npz"))
    assert f"recording: runs/{path.name}" in out
    assert load_recording(path).meta["status"] == "success"


def test_a_failing_task_exits_1_and_keeps_its_recording(capsys, tmp_path):
    program = tmp_path / "t.cos"
    program.write_text("tool peg\nstart at qdown\nwait until contact or timeout 0.2 s\n")
    code, out, _ = run(capsys, "run", str(program), "--record", str(tmp_path / "r.npz"))
    assert code == 1 and "FAILED: line 3: timeout" in out
    assert load_recording(tmp_path / "r.npz").meta["status"] == "failed"


def test_a_program_that_does_not_compile_exits_2_without_running(capsys, tmp_path):
    program = tmp_path / "bad.cos"
    program.write_text("wait 2\n")
    code, out, err = run(capsys, "run", str(program), "--record", str(tmp_path / "r.npz"))
    assert code == 2 and "bad.cos:1:6: error" in err and not (tmp_path / "r.npz").exists()
    assert run(capsys, "run", str(tmp_path / "none.cos"))[0] == 2
    assert run(capsys, "run", str(program), "--duration-limit", "0")[0] == 2


def test_plotting_a_broken_recording_is_a_clear_error(capsys, tmp_path):
    (tmp_path / "x.npz").write_bytes(b"PK\x03\x04broken")
    code, _, err = run(capsys, "plot", str(tmp_path / "x.npz"))
    assert code == 2 and "unreadable or truncated" in err and "Traceback" not in err


def test_ctrl_c_stops_the_run_exits_130_and_keeps_the_recording(tmp_path):
    program = tmp_path / "long.cos"
    program.write_text("tool peg\nstart at qdown\nwait 60 s\n")
    # a child of pytest may inherit SIGINT ignored (as under `&` in a shell): restore Python's handler first
    code = "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); sys.argv[0] = 'cosmos'; from cosmos_lang.cli.main import main; raise SystemExit(main())"
    child = subprocess.Popen([sys.executable, "-c", code, "run", str(program), "--realtime", "--record", str(tmp_path / "r.npz")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(5.0)  # under way: compiled, holding its 60 s wait (paced at real time, so it is)
    assert child.poll() is None
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    assert child.returncode == 130, (out, err)
    assert "INTERRUPTED" in out and "Traceback" not in err
    recording = load_recording(tmp_path / "r.npz")
    assert recording.meta["status"] == "interrupted" and recording.ticks > 0

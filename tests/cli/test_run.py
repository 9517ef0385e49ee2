"""`cosmos run` and `cosmos plot`: exit codes, summary, JSON, recordings, plots, Ctrl-C."""

from __future__ import annotations

import json
import os
import re
import signal
import time
from pathlib import Path

import pytest

from cosmos_lang import load_recording
from cosmos_lang.errors import ModelError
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


LONG = "tool peg\nstart at qdown\nwait 60 s\n"
UNDER_WAY = r"line 3: wait 60 s"  # the progress line of the running statement (flushed on a pipe)


@pytest.mark.parametrize("signum, name", [
    (signal.SIGINT, "Ctrl-C"),
    (signal.SIGTERM, "SIGTERM"),
    pytest.param(signal.SIGHUP, "SIGHUP", marks=pytest.mark.slow),
])
def test_a_signal_stops_the_run_exits_130_and_keeps_the_recording(cosmos_child, tmp_path, signum, name):
    (tmp_path / "long.cos").write_text(LONG)
    child = cosmos_child("run", tmp_path / "long.cos", "--realtime", "--record", tmp_path / "r.npz")
    child.wait_for(UNDER_WAY)
    child.send_signal(signum)
    code, out, err = child.finish()
    assert code == 130, (out, err)
    assert f"INTERRUPTED: stopped at line 3 by {name}" in out and "recording: " in out and "Traceback" not in err
    recording = load_recording(tmp_path / "r.npz")
    assert recording.meta["status"] == "interrupted" and recording.ticks > 0
    assert recording.meta["run"]["pid"] == child.pid
    assert not list(tmp_path.glob(".*.part"))  # the temporary file was published, not left


def _interrupted_start_up(code: int, err: str, tmp_path: Path, name: str) -> None:
    words = [line for line in err.splitlines() if not line.startswith(("#", "import ", "wrote "))]  # minus python -v
    assert code == 130, err[-3000:]
    assert f"cosmos run: interrupted ({name})" in words and "Traceback" not in err, "\n".join(words)
    assert not list(tmp_path.rglob("*.npz")) and not list(tmp_path.rglob("*.part")), "nothing half-written"


def test_ctrl_c_while_the_run_imports_mujoco_is_one_line_and_writes_nothing(cosmos_child, tmp_path):
    (tmp_path / "long.cos").write_text(LONG)
    # python -v says on stderr which module it loads: the signal lands while MuJoCo's is loading
    child = cosmos_child("run", tmp_path / "long.cos", "--record", tmp_path / "r.npz", python_flags=("-v",))
    child.wait_for(r"mujoco/__init__", stream="stderr")
    child.send_signal(signal.SIGINT)
    code, _, err = child.finish()
    _interrupted_start_up(code, err, tmp_path, "Ctrl-C")


def test_sigterm_while_the_kernels_compile_is_one_line_and_writes_nothing(cosmos_child, tmp_path):
    (tmp_path / "long.cos").write_text(LONG)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}  # an empty cache: it must compile
    child = cosmos_child("run", tmp_path / "long.cos", "--record", tmp_path / "runs" / "r.npz", env=env)
    child.wait_for(r"compiling the controller's kernels \(first run", stream="stderr")
    child.send_signal(signal.SIGTERM)
    code, _, err = child.finish()
    _interrupted_start_up(code, err, tmp_path, "SIGTERM")


def test_an_error_that_a_signal_caused_is_reported_as_the_interruption(capsys, monkeypatch, tmp_path):
    # A KeyboardInterrupt raised inside a C extension's import comes out as ImportError (pybind11's module init)
    from cosmos_lang.cli import run as run_command

    def interrupted_import(args):
        try:
            os.kill(os.getpid(), signal.SIGTERM)  # the handler raises here, in this thread
            pytest.fail("the signal was not taken")
        except KeyboardInterrupt as exc:
            raise ImportError("initialization failed") from exc
        return 0

    monkeypatch.setattr(run_command, "run", interrupted_import)
    before = signal.getsignal(signal.SIGTERM)
    code, out, err = run(capsys, "run", "x.cos")
    assert code == 130 and err == "cosmos run: interrupted (SIGTERM)\n"
    assert signal.getsignal(signal.SIGTERM) is before  # main() put the handlers back


# ---------------------------------------------------------------- destinations, checked before the run
@pytest.fixture
def unwritable(tmp_path) -> Path:
    """A folder in which this process cannot create a file (root may write anywhere but in /sys)."""
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    for candidate in (folder, Path("/sys")):
        try:
            (candidate / "probe").touch()
            (candidate / "probe").unlink()
        except OSError:
            yield candidate
            break
    else:
        pytest.skip("no folder here refuses a new file")
    folder.chmod(0o700)


@pytest.mark.parametrize("option", ["--json", "--plot", "--record"])
def test_an_unwritable_destination_is_refused_before_the_run(capsys, tmp_path, unwritable, option):
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    ext = {"--json": "json", "--plot": "png", "--record": "npz"}[option]
    record = ["--record", str(tmp_path / "r.npz")] if option != "--record" else []
    code, out, err = run(capsys, "run", str(program), *record, option, str(unwritable / f"out.{ext}"))
    assert code == 2 and "Traceback" not in err
    assert err.startswith(f"cosmos run: error: {option} {unwritable / f'out.{ext}'}: cannot write in {unwritable} (")
    assert out == "" and not (tmp_path / "r.npz").exists()  # refused before the run: nothing ran


def test_a_destination_below_a_file_or_a_folder_given_as_a_file_is_said_plainly(capsys, tmp_path):
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    (tmp_path / "notes.txt").write_text("a file\n")
    code, _, err = run(capsys, "run", str(program), "--record", str(tmp_path / "notes.txt" / "r.npz"))
    assert code == 2 and f"{tmp_path / 'notes.txt'} is a file, not a folder" in err and "File exists" not in err
    code, _, err = run(capsys, "run", str(program), "--json", str(tmp_path))
    assert code == 2 and f"--json {tmp_path}: is a folder" in err
    code, _, err = run(capsys, "run", str(program), "--plot", str(tmp_path / "p.jpeg2000"))
    assert code == 2 and "one of .png, .pdf, .svg" in err


def test_a_json_write_that_fails_after_the_run_is_one_line_and_keeps_the_recording(capsys, tmp_path, monkeypatch, unwritable):
    from cosmos_lang.cli import run as run_command

    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    checked = run_command.check_destination
    # the folder was writable when checked, and is not any more when the run ends
    monkeypatch.setattr(run_command, "check_destination", lambda path, what, **kw: path if what == "--json" else checked(path, what, **kw))
    code, out, err = run(capsys, "run", str(program), "--record", str(tmp_path / "r.npz"), "--json", str(unwritable / "s.json"))
    assert code == 2 and "Traceback" not in err
    assert err.strip().startswith(f"cosmos run: error: --json: {unwritable / 's.json'}: cannot write here (") and len(err.strip().splitlines()) == 1
    assert f"{program}: ok" in out and load_recording(tmp_path / "r.npz").meta["status"] == "success"


# ---------------------------------------------------------------- no run replaces another's
def test_an_existing_record_file_is_refused_before_the_run_unless_overwrite(capsys, tmp_path):
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    (tmp_path / "r.npz").write_bytes(b"an earlier run's")
    code, out, err = run(capsys, "run", str(program), "--record", str(tmp_path / "r.npz"))
    assert code == 2 and f"--record {tmp_path / 'r.npz'}: exists already" in err and "--overwrite" in err and out == ""
    assert (tmp_path / "r.npz").read_bytes() == b"an earlier run's"
    code, out, _ = run(capsys, "run", str(program), "-q", "--record", str(tmp_path / "r.npz"), "--overwrite")
    assert code == 0 and load_recording(tmp_path / "r.npz").meta["status"] == "success"


def test_two_runs_in_the_same_second_keep_both_recordings(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(time, "strftime", lambda fmt, *t: "20250101-120000")  # both runs start in one second
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    outs = [run(capsys, "run", str(program), "-q")[1] for _ in range(2)]
    assert "recording: runs/w-20250101-120000.npz" in outs[0]
    assert "recording: runs/w-20250101-120000-2.npz" in outs[1]
    assert all(load_recording(p).meta["status"] == "success" for p in (tmp_path / "runs").glob("w-*.npz"))


def _two_concurrent_interrupted_runs(cosmos_child, tmp_path: Path, *options: str):
    (tmp_path / "long.cos").write_text(LONG)
    children = [cosmos_child("run", tmp_path / "long.cos", "--realtime", *options, cwd=tmp_path) for _ in range(2)]
    for child in children:  # both under way: both have checked their destination, neither has written it
        child.wait_for(UNDER_WAY)
    for child in children:
        child.send_signal(signal.SIGINT)
    written = {}
    for child in children:
        code, out, err = child.finish()
        assert code == 130, (out, err)
        [path] = re.findall(r"^recording: (\S+)", out, re.MULTILINE)
        written[child.pid] = tmp_path / path
    assert len(set(written.values())) == 2
    for pid, path in written.items():  # each file holds the run that said it wrote it
        assert load_recording(path).meta["run"]["pid"] == pid
    return written


def test_two_concurrent_runs_with_one_record_path_keep_both(cosmos_child, tmp_path):
    written = _two_concurrent_interrupted_runs(cosmos_child, tmp_path, "--record", "shared.npz")
    assert sorted(p.name for p in written.values()) == ["shared-2.npz", "shared.npz"]


@pytest.mark.slow
def test_two_concurrent_runs_with_default_names_keep_both(cosmos_child, tmp_path):
    written = _two_concurrent_interrupted_runs(cosmos_child, tmp_path)
    assert all(p.parent == tmp_path / "runs" and p.name.startswith("long-") for p in written.values())


# ---------------------------------------------------------------- words
@pytest.mark.parametrize("command", ["run", "check", "compile"])
def test_a_folder_or_a_device_given_as_the_program_is_named_as_such(capsys, tmp_path, command):
    code, _, err = run(capsys, command, str(tmp_path))
    assert code == 2 and f"cannot read {tmp_path}: it is a directory" in err
    code, _, err = run(capsys, command, os.devnull)
    assert code == 2 and f"cannot read {os.devnull}: it is not a regular file but a character device" in err
    assert "no such file" not in err
    code, _, err = run(capsys, command, str(tmp_path / "none.cos"))
    assert code == 2 and "no such file" in err


def test_the_help_says_what_a_signal_does_and_that_recordings_are_never_replaced(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    for words in ("130 interrupted (Ctrl-C, SIGTERM or SIGHUP", "recording is written", "--overwrite",
                  "never replaces another", "checked before the run"):
        assert words in out, words


def test_a_bad_observer_bandwidth_or_model_is_a_usage_error(capsys):
    code, _, err = run(capsys, "run", str(FIRST), "--observer", "-3")
    assert code == 2
    assert "--observer: the observer's bandwidth must be > 0 rad/s, got -3" in err and "hint: for example 100, or off" in err
    code, _, err = run(capsys, "run", str(FIRST), "--observer", "fast")
    assert code == 2 and "--observer: the observer is a bandwidth in rad/s, off or auto, not 'fast'" in err
    code, _, err = run(capsys, "run", str(FIRST), "--model", "exact")
    assert code == 2 and "--model: unknown model 'exact'" in err and "hint: the model is nominal, identified or auto" in err


def test_the_observer_asked_for_runs_and_is_recorded(tmp_path):
    """`run_file(observer_rad_s=...)` (and `cosmos run --observer`): the plan's controller has it, so the recording says so."""
    import cosmos_lang

    rec = cosmos_lang.run_file(FIRST, observer_rad_s=100)
    assert rec.meta["status"] == "success"
    assert rec.meta["plan"]["controller"]["disturbance_observer_rad_s"] == 100.0
    with pytest.raises(ModelError, match="the observer's bandwidth must be > 0 rad/s"):
        cosmos_lang.run_file(FIRST, observer_rad_s=0)


def test_off_the_ideal_plant_the_controller_calibrates_unless_told_otherwise(tmp_path):
    """`run_file(plant="realistic")`: the identified model, in the recording (the plan's controller, and what the
    calibration measured in meta.plant.identified), no observer; `model="nominal"`: not calibrated. On the ideal plant:
    neither, unless asked. With encoder-estimated rates the velocity limits' filter is on either way."""
    import cosmos_lang

    rec = cosmos_lang.run_file(FIRST, plant="realistic", seed=1)
    controller = rec.meta["plan"]["controller"]
    assert (controller["identify_model"], controller["disturbance_observer_rad_s"]) == (True, None)
    assert controller["velocity_limit_filter_hz"] == 3.0
    identified = rec.meta["plant"]["identified"]
    assert len(identified["coulomb_Nm"]) == 6 and identified["gravity_rms_after_Nm"] < identified["gravity_rms_before_Nm"]
    rec = cosmos_lang.run_file(FIRST, plant="realistic", seed=1, model="nominal", observer_rad_s=None)
    controller = rec.meta["plan"]["controller"]
    assert (controller["identify_model"], controller["disturbance_observer_rad_s"]) == (False, None)
    assert "identified" not in rec.meta["plant"] and controller["velocity_limit_filter_hz"] == 3.0
    rec = cosmos_lang.run_file(FIRST)
    controller = rec.meta["plan"]["controller"]
    assert (controller["identify_model"], controller["disturbance_observer_rad_s"], controller["velocity_limit_filter_hz"]) == (
        False, None, None)

"""The `cosmos` command line: help, version, info, hold, and errors without tracebacks."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys

import pytest

from cosmos_lang import __version__
from cosmos_lang.cli.main import main
from cosmos_lang.robot.params import default_params_path


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_help_lists_the_commands(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for word in ("info", "hold", "exit codes", "PUMA 560"):
        assert word in out


def test_no_command_prints_help_and_exits_2(capsys):
    code, out, _ = run(capsys)
    assert code == 2 and "usage: cosmos" in out


def test_version(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"cosmos {__version__}"


def test_info_prints_joints_limits_timestep_configurations_and_tools(capsys):
    code, out, _ = run(capsys, "info")
    assert code == 0
    for text in ("PUMA 560", "1 ms", "q min [deg]", "torque limit [N m]", "186.4", "-225", "qn", "-180", "peg", "probe"):
        assert text in out, text
    assert str(default_params_path()) in out


def test_hold_prints_the_final_joint_error(capsys):
    code, out, _ = run(capsys, "hold", "qn", "--seconds", "0.2", "--no-friction")
    assert code == 0
    assert "held qn for 0.2 s" in out and "largest drift of any joint over the run" in out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["hold", "home"], "unknown configuration 'home'"),
        (["info", "--tool", "gripper"], "unknown tool 'gripper'"),
        (["hold", "--seconds", "-1"], "--seconds must be a finite time > 0"),
    ],
)
def test_user_mistakes_exit_2_with_a_message(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err and "Traceback" not in err


def test_a_broken_parameter_file_is_reported_with_its_name(capsys, tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(default_params_path().read_text().replace("mass_kg = 17.4", "mass_kg = -1"))
    code, _, err = run(capsys, "info", "--params", str(path))
    assert code == 2
    assert f"{path}: link[2].mass_kg: must be > 0" in err


def test_the_console_script_is_installed():
    exe = shutil.which("cosmos") or shutil.which("cosmos", path=str(__import__("pathlib").Path(sys.executable).parent))
    assert exe, "the `cosmos` console script is not on PATH"
    result = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and __version__ in result.stdout


def test_validate_quick_prints_the_table_and_writes_json(capsys, tmp_path):
    path = tmp_path / "validate.json"
    code, out, _ = run(capsys, "validate", "--quick", "--json", str(path))
    for text in ("decoupling", "baselines", "two-rate", "redundant", "singularities", "force", "obstacles", "contour", "corners", "stops", "joint limits", "robustness"):
        assert text in out, text
    report = json.loads(path.read_text())
    assert code == (0 if report["passed"] else 1)  # exit 1 when a claim fails
    # issue 12's continuous-motion rows are measured to miss some bounds (tests/validation/test_validation.py); no other may
    failing = [row for row in report["rows"] if row["passed"] is False]
    assert {row["section"] for row in failing} <= {"contour", "corners", "stops"}
    holding = len(report["rows"]) - len(failing)
    assert f"{holding} of {len(report['rows'])} rows hold" in out


@pytest.mark.slow
def test_bench_reports_ratios_to_mj_step(capsys, tmp_path):
    path = tmp_path / "bench.json"
    # the controller's rows (the latency rows' own test, tests/cli/test_bench.py, runs them small)
    code, out, _ = run(capsys, "bench", "--check", "--only", "controller", "--repeats", "1", "--json", str(path))
    assert "real-time factor" in out
    rows = json.loads(path.read_text())["rows"]
    # Whether a speed target is met depends on the machine's load (this test runs beside others): the exit
    # code must say which, and a miss must be named; the targets themselves are `cosmos bench`'s business.
    missed = [r for r in rows if r.get("met") is False]
    assert code == (1 if missed else 0), (code, missed)
    assert all(f"target missed: {r['name'].strip()}" in out for r in missed)
    assert rows[0]["ratio"] == 1.0 and rows[0]["floor"] == "mj_step"
    assert all(r["value"] > 0 for r in rows)  # timings exist; their size is the benchmark's business, not a test's


def test_the_compile_notice_reads_numbas_cache_and_comes_only_when_it_will_compile(capsys, tmp_path):
    import numba

    from cosmos_lang.control.precompile import KernelGroup, cached, dispatchers, groups_for

    for group in KernelGroup:  # a renamed kernel breaks this test, not the notice
        for kernel in dispatchers(group, 6):
            assert isinstance(kernel, numba.core.dispatcher.Dispatcher), group
    program = tmp_path / "w.cos"
    program.write_text("wait 100 ms\n")
    assert main(["run", str(program), "--no-record"]) == 0  # compiled now if it was not
    assert cached(groups_for(obstacles=False), 6) is True
    assert "compiling" not in capsys.readouterr().err
    assert main(["run", str(program), "--no-record"]) == 0
    assert "compiling" not in capsys.readouterr().err  # warm: no notice
    probe = "from cosmos_lang.control.precompile import cached, groups_for; print(cached(groups_for(False), 6))"
    cold = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty")})
    assert cold.stdout.strip() == "False", cold.stderr


def test_sigterm_ends_a_repl_at_once_rather_than_being_taken_for_ctrl_c(cosmos_child):
    # the REPL takes Ctrl-C as "drop the line"; SIGTERM keeps its default: the process ends
    child = cosmos_child("repl", stdin=subprocess.PIPE)  # stdin stays open: the session waits for input
    child.wait_for(r"joints \(")  # the session is up, at its prompt
    child.send_signal(signal.SIGTERM)
    code, out, err = child.finish()
    assert code == -signal.SIGTERM, (out, err)

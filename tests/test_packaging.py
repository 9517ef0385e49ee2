"""A non-editable install into a fresh virtual environment finds its data (sim/, grammar/) and runs a program end to end."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def sh(*cmd, cwd: Path, timeout: float = 600) -> str:
    result = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{result.stdout}\n{result.stderr}"
    return result.stdout


@pytest.mark.slow
def test_wheel_in_a_fresh_venv_loads_the_model(tmp_path):
    wheels = tmp_path / "wheels"
    sh(sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", wheels, ROOT, cwd=tmp_path)
    (wheel,) = wheels.glob("cosmos_lang-*.whl")
    venv = tmp_path / "venv"
    sh(sys.executable, "-m", "venv", venv, cwd=tmp_path)
    python = venv / "bin" / "python"
    sh(python, "-m", "pip", "install", "--quiet", wheel, cwd=tmp_path)

    # Run from an empty folder so that nothing of the source checkout can be imported.
    work = tmp_path / "elsewhere"
    work.mkdir()
    probe = (
        "import cosmos_lang, pathlib\n"
        "from cosmos_lang.resources import data_dir\n"
        "from cosmos_lang.robot import Puma560\n"
        "from cosmos_lang.plant import Plant\n"
        "arm = Puma560('peg'); plant = Plant()\n"
        "plant.reset(arm.named('qn'))\n"
        "print(pathlib.Path(cosmos_lang.__file__).parent)\n"
        "print(data_dir('sim'))\n"
        "print(data_dir('grammar'))\n"
    )
    package, sim, grammar = sh(python, "-c", probe, cwd=work).split()
    assert Path(package).is_relative_to(venv)
    assert Path(sim) == Path(package) / "sim" and Path(grammar) == Path(package) / "grammar"
    info = sh(venv / "bin" / "cosmos", "info", cwd=work)
    assert str(Path(package) / "sim" / "puma560.toml") in info
    sh(venv / "bin" / "cosmos", "hold", "qn", "--seconds", "0.1", cwd=work)
    # the whole pipeline from the installed package: grammar, compiler, runtime, recording, Meshcat export
    (work / "tiny.cos").write_text("tool peg\nstart at qdown\nmove by trans(0 mm, 0 mm, 10 mm) in tool\nexpect distance to qdown > 5 mm\n")
    sh(venv / "bin" / "cosmos", "check", "tiny.cos", cwd=work)
    sh(venv / "bin" / "cosmos", "run", "tiny.cos", "-q", "--record", "tiny.npz", cwd=work)
    sh(venv / "bin" / "cosmos", "replay", "tiny.npz", "--html", "tiny.html", cwd=work)
    assert (work / "tiny.html").stat().st_size > 100_000  # the viewer's script is inlined

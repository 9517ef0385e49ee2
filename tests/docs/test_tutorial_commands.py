"""docs/tutorial.md's `cosmos plot` command works as written, with one recording in runs/ or several."""

from __future__ import annotations

import glob
import re
import shlex
import shutil
from pathlib import Path

import pytest

from cosmos_lang import compile_source
from cosmos_lang.cli.main import main
from cosmos_lang.runtime.api import run_plan

DOC = (Path(__file__).resolve().parents[2] / "docs" / "tutorial.md").read_text()
PLOT = re.search(r"^cosmos plot runs/.*$", DOC, re.M).group(0)


def shell_words(command: str) -> list[str]:
    """The arguments a POSIX shell passes (patterns expanded, sorted; a pattern that matches nothing stays)."""
    words = []
    for word in shlex.split(command):
        words += sorted(glob.glob(word)) or [word] if glob.has_magic(word) else [word]
    return words


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "r.npz"
    result, _ = run_plan(compile_source("tool peg\nstart at qdown\nwait 0.05 s\n", "05_peg_in_hole.cos"), record=path)
    assert result.ok
    return path


@pytest.mark.parametrize("runs", [1, 3])
def test_the_plot_command_of_the_tutorial_works_whatever_is_in_runs(runs, recording, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    names = [f"05_peg_in_hole-2026010{k}-120000" for k in range(1, runs + 1)]
    for name in names:
        shutil.copy(recording, tmp_path / "runs" / f"{name}.npz")
    (tmp_path / "runs" / "01_first_move-20260101-120000.npz").write_bytes(b"not matched by the pattern")
    words = shell_words(PLOT)
    assert words[0] == "cosmos"
    assert main(words[1:]) == 0, capsys.readouterr().err
    expected = ["peg.png"] if runs == 1 else [f"peg-{name}.png" for name in names]
    assert sorted(p.name for p in tmp_path.glob("*.png")) == expected
    assert ("`peg.png`" if runs == 1 else "`peg-05_peg_in_hole-<date>-<time>.png`") in DOC  # the names the text gives

"""`cosmos plot`: several recordings, one figure each, named by the rule its --help states."""

from __future__ import annotations

from pathlib import Path

import pytest

from cosmos_lang.cli.main import main
from cosmos_lang.cli.plot import figure_paths
from cosmos_lang.errors import CosmosError

PNG = b"\x89PNG\r\n\x1a\n"


def test_without_output_each_figure_goes_beside_its_recording():
    assert figure_paths([Path("runs/a.npz"), Path("b.npz")], None) == [Path("runs/a.png"), Path("b.png")]


def test_one_recording_goes_to_the_output_file_as_named():
    assert figure_paths([Path("runs/a.npz")], "peg.svg") == [Path("peg.svg")]


def test_several_recordings_get_the_output_name_a_dash_and_their_own_name():
    paths = figure_paths([Path("runs/p-1.npz"), Path("runs/p-2.npz")], "out/peg.pdf")
    assert paths == [Path("out/peg-p-1.pdf"), Path("out/peg-p-2.pdf")]
    assert figure_paths([Path("a.npz"), Path("b.npz")], "peg") == [Path("peg-a.png"), Path("peg-b.png")]


def test_a_folder_takes_each_figure_by_the_recordings_name(tmp_path):
    assert figure_paths([Path("runs/a.npz")], "plots/") == [Path("plots/a.png")]
    assert figure_paths([Path("runs/a.npz"), Path("b.npz")], str(tmp_path)) == [tmp_path / "a.png", tmp_path / "b.png"]


def test_two_figures_of_the_same_name_are_refused_before_anything_is_written():
    with pytest.raises(CosmosError, match="would both be plotted to plots/a.png"):
        figure_paths([Path("x/a.npz"), Path("y/a.npz")], "plots/")


@pytest.fixture(scope="module")
def two_recordings(tmp_path_factory):
    from cosmos_lang import compile_source
    from cosmos_lang.runtime.api import run_plan

    folder = tmp_path_factory.mktemp("runs")
    for name in ("p-1", "p-2"):
        result, _ = run_plan(compile_source("tool peg\nstart at qdown\nwait 0.05 s\n", "p.cos"), record=folder / f"{name}.npz")
        assert result.ok
    return folder


def test_the_tutorials_command_plots_every_match_with_one_figure_each(two_recordings, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    recordings = sorted(str(p) for p in two_recordings.glob("p-*.npz"))  # what the shell makes of runs/p-*.npz
    assert main(["plot", *recordings, "-o", "peg.png"]) == 0
    assert (tmp_path / "peg-p-1.png").read_bytes()[:8] == PNG and (tmp_path / "peg-p-2.png").read_bytes()[:8] == PNG
    assert capsys.readouterr().out.count("plot: ") == 2
    assert main(["plot", recordings[0], "--out", "one.png"]) == 0 and (tmp_path / "one.png").read_bytes()[:8] == PNG


def test_a_broken_recording_among_several_is_named_the_others_are_plotted_and_the_exit_is_2(two_recordings, tmp_path, capsys):
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"PK\x03\x04broken")
    code = main(["plot", str(broken), str(two_recordings / "p-1.npz"), "-o", f"{tmp_path}/"])
    out, err = capsys.readouterr()
    assert code == 2 and (tmp_path / "p-1.png").exists()
    assert f"cosmos plot: error: {broken}: the recording is unreadable" in err and "1 of 2 recordings not plotted" in err


def test_a_pattern_that_matched_nothing_says_so(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "runs" / "05_peg_in_hole-*.npz")]) == 2
    err = capsys.readouterr().err
    assert "no such recording" in err and "no file matches this pattern" in err

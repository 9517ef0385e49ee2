"""`cosmos hold`: one unit for every angle (degrees, as `cosmos info`), said in the headings; bad times are errors."""

from __future__ import annotations

import re

import pytest

from cosmos_lang.cli.main import main


def test_every_angle_is_in_degrees_and_the_headings_say_so(capsys):
    assert main(["hold", "qn", "--seconds", "0.05", "--no-friction"]) == 0
    out = capsys.readouterr().out
    assert "rad" not in out, out
    assert "Joint drift under gravity compensation [deg]" in out and "q final - q start [deg]" in out
    assert re.search(r"largest drift of any joint over the run: \S+ deg", out), out


@pytest.mark.parametrize("option", [["--seconds", "inf"], ["--seconds", "0"], ["--timestep", "nan"], ["--timestep", "-1"]])
def test_a_time_that_is_not_finite_and_positive_is_a_one_line_error(option, capsys):
    assert main(["hold", "qn", *option]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cosmos hold: error: {option[0]} must be a finite time > 0"), err

"""The tutorial's REPL section: its command table is complete and its transcript is what the REPL prints."""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang import load_recording
from cosmos_lang.cli.main import main
from cosmos_lang.repl.commands import COMMANDS
from cosmos_lang.repl.input import PlainReader
from cosmos_lang.repl.loop import repl
from cosmos_lang.repl.state import ReplSession

DOC = (Path(__file__).resolve().parents[2] / "docs" / "tutorial.md").read_text()
SECTION = DOC[DOC.index("## The REPL"):]
TRANSCRIPT = re.search(r"```text\n\$ cosmos repl\n(.*?)cosmos> \^D\n```", SECTION, re.S).group(1).splitlines()
NUMBER = re.compile(r"-?\d+\.\d+")


def test_the_section_lists_every_monitor_command():
    table = re.findall(r"^\| `([a-z]+)", SECTION, re.M) + re.findall(r"`quit`, `(exit)`", SECTION)
    assert set(table) == set(COMMANDS)


@pytest.mark.slow
def test_the_transcript_is_what_the_repl_prints(monkeypatch, capsys, tmp_path):
    inputs = [re.sub(r"^(cosmos|   \.\.\.)> ", "", line) for line in TRANSCRIPT if re.match(r"(cosmos|   \.\.\.)> ", line)]
    expected = [line for line in TRANSCRIPT if not re.match(r"(cosmos|   \.\.\.)> ", line)]
    monkeypatch.chdir(tmp_path)
    # as typed at a terminal: each input counts its lines from 1 and the session goes on after the error
    reader = PlainReader(io.StringIO("\n".join(inputs) + "\n"))
    assert repl(ReplSession(), reader, script=False) == 0
    shown = [line for line in capsys.readouterr().out.splitlines() if line]
    assert [NUMBER.sub("#", line) for line in shown] == [NUMBER.sub("#", line) for line in expected]
    for got, want in zip(shown, expected):  # the figures agree to the last digit shown, give or take a little
        for a, b in zip(NUMBER.findall(got), NUMBER.findall(want)):
            assert float(a) == pytest.approx(float(b), abs=0.05 + 0.002 * abs(float(b))), (got, want)
    assert main(["run", "demo.cos", "--record", "run.npz", "-q"]) == 0
    # the saved program does what the session did: same path, same forces (the session carries the
    # servo state from one input to the next, so leaving the comply block does not snap back)
    session, program = load_recording("demo.npz"), load_recording("run.npz")
    np.testing.assert_allclose(session.position_m[-1], program.position_m[-1], atol=1e-3)
    # the touch brakes within its own limits once it feels 3 N (5 m/s^2, 1000 m/s^3 from 20 mm/s: 0.04 mm further on),
    # so it presses only a little past the threshold; the comply block then holds about 10 N
    for rec in (session, program):
        assert rec.wrench_frame[:, 2].min() > -5.0 and 10.0 < rec.wrench_frame[:, 2].max() < 12.0

"""`run_plan`: the recording is written whole, though a signal comes while it is written."""

from __future__ import annotations

import os
import signal

import pytest

from cosmos_lang import compile_source
from cosmos_lang.cli.interrupts import Interrupted, interrupts
from cosmos_lang.recording.recording import Recording, load_recording
from cosmos_lang.runtime.api import run_plan


def test_a_signal_during_the_write_waits_for_it_then_takes_effect(tmp_path, monkeypatch):
    save = Recording.save

    def save_and_be_signalled(self, path, **options):
        os.kill(os.getpid(), signal.SIGTERM)  # while the file is written
        return save(self, path, **options)

    monkeypatch.setattr(Recording, "save", save_and_be_signalled)
    with interrupts() as received:
        with pytest.raises(Interrupted, match="SIGTERM"):
            run_plan(compile_source("wait 50 ms\n"), record=tmp_path / "r.npz")
    assert received.signum == signal.SIGTERM
    assert load_recording(tmp_path / "r.npz").meta["status"] == "success"  # whole, then the signal
    assert not list(tmp_path.glob(".*.part"))

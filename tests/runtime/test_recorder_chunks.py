"""The recorder decodes its raw lines in chunks: the recording is the same whatever the chunk's size."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.lang.api import compile_source
from cosmos_lang.recording.recording import CHANNELS
from cosmos_lang.runtime import recorder as R
from cosmos_lang.runtime.executor import Executor

PROGRAM = """tool probe
start at qdown
obstacle ball sphere radius 40 mm at trans(450 mm, 350 mm, 600 mm)
obstacle puck sphere radius 20 mm at trans(300 mm, -500 mm, 300 mm)
    moving velocity (0 mm/s, 10 mm/s, 0 mm/s)
move by trans(0 mm, 40 mm, 0 mm) in world speed 100 mm/s
wait 0.2 s
move by trans(0 mm, -40 mm, 0 mm) in world speed 100 mm/s
"""


def run(chunk_ticks: int, monkeypatch):
    monkeypatch.setattr(R, "CHUNK_TICKS", chunk_ticks)
    executor = Executor(compile_source(PROGRAM, "chunks.cos"))
    result, recording = executor.run()
    assert result.ok, result.message
    return executor.recorder, recording


def test_the_channels_do_not_depend_on_the_chunk_size(monkeypatch):
    _, whole = run(1_000_000, monkeypatch)  # one chunk: never decoded before the end
    recorder, chunked = run(97, monkeypatch)  # many chunks, the last one partial
    assert recorder._decoded == recorder.n and recorder._store.ticks == recorder.n  # every tick through the store
    assert whole.ticks == chunked.ticks > 3 * 97
    for name in CHANNELS:
        assert np.array_equal(whole.channels[name], chunked.channels[name]), name
        assert whole.channels[name].dtype == chunked.channels[name].dtype, name
    assert np.ptp(chunked.channels["obstacle_position_m"][:, 1, 1]) > 0.0  # the moving one's poses, tick by tick


@pytest.mark.parametrize("start, stop", [(0, 1), (5, 300), (96, 98), (250, 251), (0, None), (120, 120)])
def test_any_range_of_ticks_reads_across_chunks(monkeypatch, start, stop):
    monkeypatch.setattr(R, "CHUNK_TICKS", 97)
    seen = []

    class Watch:  # a live view: the last tick, at every tick
        def tick(self, t_s, recorder):
            seen.append(recorder.latest()["time_s"])

    executor = Executor(compile_source(PROGRAM, "chunks.cos"), observers=(Watch(),))
    recorder = executor.recorder
    executor.run()
    whole = recorder.channels()
    part = recorder.channels(start, stop)
    for name in CHANNELS:
        assert np.array_equal(part[name], whole[name][start:stop]), name
    assert len(seen) > 3 * 97
    assert np.array_equal(np.array(seen), whole["time_s"][-len(seen):])  # latest(), tick by tick, chunk edges included

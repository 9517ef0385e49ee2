"""`ChannelStore` gives back exactly what was appended, from its file or, when the disk refuses, from memory."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.runtime import channel_store
from cosmos_lang.runtime.channel_store import ChannelStore


def chunk(start: int, ticks: int) -> dict[str, np.ndarray]:
    t = np.arange(start, start + ticks, dtype=float)
    return {
        "time_s": t,
        "rotation": np.outer(t, np.arange(9.0)).reshape(ticks, 3, 3),
        "saturated": (np.arange(start, start + ticks) % 3) == 0,
        "line": np.arange(start, start + ticks, dtype="i4"),
        "clearance_m": np.zeros((ticks, 0)),  # no obstacles: a channel of no columns
    }


def whole(ticks: int) -> dict[str, np.ndarray]:
    return chunk(0, ticks)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 40), min_size=0, max_size=6), st.integers(0, 250), st.integers(0, 250))
def test_read_and_join_give_back_every_tick(sizes, a, b):
    store, start = ChannelStore(), 0
    for size in sizes:
        store.append(chunk(start, size))
        start += size
    store.append(chunk(start, 0))  # (an empty chunk: the layouts are known even when nothing ran)
    expected = whole(start)
    lo, hi = sorted((a, b))
    part = store.read(lo, hi)
    for name, array in expected.items():
        assert np.array_equal(part[name], array[lo:hi]) and part[name].dtype == array.dtype, name
    joined = store.join()
    for name, array in expected.items():
        assert np.array_equal(joined[name], array) and joined[name].dtype == array.dtype, name
        assert joined[name].shape == array.shape
    store.append(chunk(start, 5))  # it goes on after a join
    assert np.array_equal(store.join()["time_s"], whole(start + 5)["time_s"])


def test_a_disk_that_refuses_keeps_the_chunks_in_memory(monkeypatch):
    def no_room(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(channel_store.tempfile, "TemporaryFile", no_room)  # (no temporary folder at all)
    store = ChannelStore()
    store.append(chunk(0, 7))
    store.append(chunk(7, 4))
    assert np.array_equal(store.join()["rotation"], whole(11)["rotation"])


def test_the_temporary_file_is_gone_after_the_join():
    store = ChannelStore()
    store.append(chunk(0, 10))
    file = store._file
    assert file is not None and not file.closed
    store.join()
    assert file.closed and store._file is None
    with pytest.raises(ValueError):
        file.seek(0)


class _FullDisk:
    """A temporary file whose disk fills up after `room` bytes: the write that crosses it fails."""

    def __init__(self, room: int):
        import io

        self._file, self.room = io.BytesIO(), room

    def write(self, data) -> int:
        if self._file.seek(0, 2) + len(data) > self.room:
            raise OSError(28, "No space left on device")
        return self._file.write(data)

    def __getattr__(self, name):
        return getattr(self._file, name)


@pytest.mark.parametrize("room", [0, 50, 300, 10_000])
def test_a_disk_that_fills_up_mid_run_loses_nothing(monkeypatch, room):
    monkeypatch.setattr(channel_store.tempfile, "TemporaryFile", lambda **kwargs: _FullDisk(room))
    store, start = ChannelStore(), 0
    for size in (3, 4, 1, 6, 2):
        store.append(chunk(start, size))
        start += size
    assert np.array_equal(store.read(2, 12)["rotation"], whole(16)["rotation"][2:12])
    joined = store.join()
    for name, array in whole(16).items():
        assert np.array_equal(joined[name], array), name

"""`ChannelStore`: a run's recorded channels so far, chunk after chunk, kept on disk until the run ends.

A long run's channels are most of its memory (about 0.7 MB per simulated second for the PUMA). Kept in
memory as pieces and joined at the end, they would be held twice at the end of the run, and the
allocator would not give the pieces' memory back: the process's peak grew by twice the channels. Here
each decoded chunk goes to an unnamed temporary file (deleted by the system when it is closed, or when the
process ends however it ends) and `join` reads every channel back into one array of its final size, so the
run holds its channels once. Should the disk refuse a chunk, that chunk stays in memory.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class _Part:
    """Ticks [start, start + ticks) of every channel: at `offsets` in the file, or the `arrays` themselves."""

    start: int
    ticks: int
    offsets: dict[str, int] | None
    arrays: dict[str, np.ndarray] | None


class ChannelStore:
    """The channels of the ticks appended so far (each `append` a dict of arrays with the ticks first)."""

    def __init__(self):
        self.ticks = 0
        self._parts: list[_Part] = []
        self._layouts: dict[str, tuple[tuple[int, ...], np.dtype]] = {}  # per channel: its shape after the ticks, its type
        self._file = None

    def append(self, arrays: dict[str, np.ndarray]) -> None:
        """Store the next ticks of every channel (arrays of as many ticks each, in the channels' order)."""
        for name, array in arrays.items():
            self._layouts.setdefault(name, (array.shape[1:], array.dtype))
        ticks = len(next(iter(arrays.values()))) if arrays else 0
        if ticks == 0:
            return
        try:
            if self._file is None:
                self._file = tempfile.TemporaryFile(prefix="cosmos-recording-")
            file, offsets = self._file, {}
            file.seek(0, 2)
            for name, array in arrays.items():
                offsets[name] = file.tell()
                if array.nbytes:  # (a channel of no columns, as the clearances without obstacles, writes nothing)
                    file.write(memoryview(np.ascontiguousarray(array)).cast("B"))
            part = _Part(self.ticks, ticks, offsets, None)
        except OSError:  # no room for it on disk (or no temporary folder): this chunk stays in memory
            part = _Part(self.ticks, ticks, None, dict(arrays))
        self._parts.append(part)
        self.ticks += ticks

    def _read_into(self, part: _Part, name: str, out: np.ndarray) -> None:
        if part.arrays is not None:
            out[...] = part.arrays[name]
            return
        if not out.nbytes:
            return
        self._file.seek(part.offsets[name])
        if self._file.readinto(memoryview(out).cast("B")) != out.nbytes:
            raise OSError(f"the recording's temporary file lost the channel {name!r}")

    def _empty(self, name: str, ticks: int) -> np.ndarray:
        shape, dtype = self._layouts[name]
        return np.empty((ticks, *shape), dtype)

    def read(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Ticks [start, stop) of every channel (new arrays)."""
        start, stop = max(start, 0), min(stop, self.ticks)
        channels = {name: self._empty(name, max(stop - start, 0)) for name in self._layouts}
        for part in self._parts:
            lo, hi = max(start, part.start), min(stop, part.start + part.ticks)
            if lo >= hi:
                continue
            for name, out in channels.items():
                whole = self._empty(name, part.ticks)
                self._read_into(part, name, whole)
                out[lo - start : hi - start] = whole[lo - part.start : hi - part.start]
        return channels

    def join(self) -> dict[str, np.ndarray]:
        """Every tick stored, one array per channel, read into its final size; from then on the store holds
        these arrays (the temporary file is closed and gone)."""
        channels = {}
        for name in self._layouts:
            channels[name] = whole = self._empty(name, self.ticks)
            for part in self._parts:
                self._read_into(part, name, whole[part.start : part.start + part.ticks])
        self._parts = [_Part(0, self.ticks, None, channels)] if self.ticks else []
        if self._file is not None:
            self._file.close()
            self._file = None
        return channels

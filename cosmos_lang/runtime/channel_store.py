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
        self._parts: list[_Part] = []  # in tick order; appending one is the only change a chunk makes here
        self._layouts: dict[str, tuple[tuple[int, ...], np.dtype]] = {}  # per channel: its shape after the ticks, its type
        self._file = None

    @property
    def ticks(self) -> int:
        """Ticks stored."""
        return self._parts[-1].start + self._parts[-1].ticks if self._parts else 0

    def append(self, arrays: dict[str, np.ndarray]) -> None:
        """Store the next ticks of every channel (arrays of as many ticks each, in the channels' order)."""
        for name, array in arrays.items():
            self._layouts.setdefault(name, (array.shape[1:], array.dtype))
        ticks = len(next(iter(arrays.values()))) if arrays else 0
        if ticks == 0:
            return
        start = None
        try:
            if self._file is None:
                self._file = tempfile.TemporaryFile(prefix="cosmos-recording-")
            file, offsets = self._file, {}
            start = file.seek(0, 2)
            for name, array in arrays.items():
                offsets[name] = file.tell()
                if array.nbytes:  # (a channel of no columns, as the clearances without obstacles, writes nothing)
                    file.write(memoryview(np.ascontiguousarray(array)).cast("B"))
            file.flush()  # (a full disk says so here, not at the end of the run)
            part = _Part(self.ticks, ticks, offsets, None)
        except OSError:  # no room for it on disk (or no temporary folder): this chunk stays in memory
            self._forget_tail(start)
            part = _Part(self.ticks, ticks, None, dict(arrays))
        self._parts.append(part)

    def _forget_tail(self, start: int | None) -> None:
        """After a failed write: cut what it left at the file's end (a later chunk may still fit). Should even
        that fail, the leftover bytes are only never read: every chunk is written after the file's end."""
        if self._file is not None and start is not None:
            try:
                self._file.truncate(start)
            except OSError:
                pass

    def _rows(self, part: _Part, name: str, lo: int, hi: int) -> np.ndarray:
        """Rows [lo, hi) of `part`'s channel `name` (a view of an in-memory part, else read from the file)."""
        if part.arrays is not None:
            return part.arrays[name][lo:hi]
        shape, dtype = self._layouts[name]
        out = np.empty((hi - lo, *shape), dtype)
        if out.nbytes:
            row_bytes = out.nbytes // (hi - lo)
            self._file.seek(part.offsets[name] + lo * row_bytes)
            if self._file.readinto(memoryview(out).cast("B")) != out.nbytes:
                raise OSError(f"the recording's temporary file lost the channel {name!r}")
        return out

    def read(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Ticks [start, stop) of every channel (new arrays), clamped to the ticks stored."""
        start = min(max(start, 0), self.ticks)
        stop = min(max(stop, start), self.ticks)
        channels = {}
        for name, (shape, dtype) in self._layouts.items():
            channels[name] = out = np.empty((stop - start, *shape), dtype)
            for part in self._parts:
                lo, hi = max(start, part.start), min(stop, part.start + part.ticks)
                if lo < hi:
                    out[lo - start : hi - start] = self._rows(part, name, lo - part.start, hi - part.start)
        return channels

    def join(self) -> dict[str, np.ndarray]:
        """Every tick stored, one array per channel, read into its final size; from then on the store holds
        these arrays (the temporary file is closed and gone)."""
        ticks = self.ticks
        channels = self.read(0, ticks)
        self._parts = [_Part(0, ticks, None, channels)] if ticks else []
        if self._file is not None:
            self._file.close()
            self._file = None
        return channels

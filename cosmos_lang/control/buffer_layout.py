"""A small allocator for the compiled kernels' flat buffers: named blocks, one after another.

The kernels exchange 1-D float64 buffers and work in scratch buffers of the
same kind (numba compiles slices of a flat array into plain pointer
arithmetic, and the servo tick then allocates nothing). numba does not check
bounds, so an offset typed by hand that overlaps its neighbour corrupts memory
silently. Every layout is therefore built here from named sizes:

    terms = Layout("terms")
    T_J = terms.add("J", TWIST, n)  # the offset of a 6 x n block
    TERMS_SIZE = terms.size

`add` places each block right after the previous one and returns its offset,
a plain int: module-level constants (or a closure's, kernel_layout.py) that
numba freezes into the compiled code as it does a literal. Blocks never overlap by construction;
`tests/control/test_kernel_layout.py` checks that, and the totals, anyway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Block:
    """One named block of a layout: `size` floats from `offset`, read as an array of `shape`."""

    name: str
    offset: int
    shape: tuple[int, ...]  # () for a scalar

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def stop(self) -> int:
        return self.offset + self.size

    def view(self, buffer: np.ndarray) -> np.ndarray:
        """The block of `buffer` as an array of `shape` (a view; a 0-d array for a scalar)."""
        return buffer[self.offset : self.stop].reshape(self.shape)


class Layout:
    """The blocks of one flat buffer, in the order they were added."""

    def __init__(self, name: str):
        self.name = name
        self._blocks: dict[str, Block] = {}

    def add(self, name: str, *shape: int) -> int:
        """Place a block of `shape` (none: a scalar) after the last one; return its offset."""
        if name in self._blocks:
            raise ValueError(f"layout {self.name!r} has a block {name!r} already")
        if not all(isinstance(n, int) and n >= 0 for n in shape):
            raise ValueError(f"block {name!r} of layout {self.name!r}: a shape is non-negative ints, got {shape!r}")
        block = Block(name, self.size, tuple(shape))
        self._blocks[name] = block
        return block.offset

    @property
    def size(self) -> int:
        """The buffer's length: the end of the last block."""
        return max((b.stop for b in self._blocks.values()), default=0)

    @property
    def blocks(self) -> tuple[Block, ...]:
        return tuple(self._blocks.values())

    def __getitem__(self, name: str) -> Block:
        return self._blocks[name]

    def unpack(self, buffer: np.ndarray) -> dict[str, np.ndarray | float]:
        """Every block of `buffer` by name: a copy shaped as the block, a float for a scalar."""
        if len(buffer) != self.size:
            raise ValueError(f"a {self.name} buffer has {self.size} floats, got {len(buffer)}")
        return {b.name: float(buffer[b.offset]) if b.shape == () else b.view(buffer).copy() for b in self.blocks}

    def __repr__(self) -> str:
        return f"Layout({self.name!r}, {len(self._blocks)} blocks, {self.size} floats)"

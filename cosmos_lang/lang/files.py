"""Reading a program's files: regular files only, as UTF-8 text, with errors a person can act on.

A program and its includes are read only if they are regular files: a FIFO
would block the compiler forever, a device could be endless (`/dev/zero`) or
have side effects (a terminal). The kind is checked with `os.stat` before the
file is opened, and again on the open file (opened without blocking), so that
a file swapped for a FIFO in between is refused too. A byte that is not UTF-8
is reported at its own line and column.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from cosmos_lang.lang.parsing.parse import MAX_SOURCE_BYTES
from cosmos_lang.lang.source import CompileError, Span

_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)


class Unreadable(Exception):
    """Why a path cannot be read as a program, in words ("no such file", "it is a directory", ...)."""


class UnreadableProgram(CompileError):
    """The program given to compile cannot be read (`.reason`: "no such file", "it is a directory", ...).

    A usage error rather than an error in a program: a command line says so and exits 2.
    """

    def __init__(self, path: Path, reason: str):
        hint = "give a .cos file" if "directory" in reason or "regular" in reason else None
        super().__init__(f"cannot read the program: {reason}", Span(str(path), 1, 1, 1, 1), hint)
        self.path, self.reason = path, reason


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "it is a directory"
    for test, name in ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return f"it is not a regular file but {name}"
    return "it is not a regular file"


def _why(error: OSError) -> str:
    if isinstance(error, FileNotFoundError):
        return "no such file"
    if isinstance(error, PermissionError):
        return "permission denied"
    if isinstance(error, IsADirectoryError):
        return "it is a directory"
    if isinstance(error, NotADirectoryError):
        return "a part of its path is not a directory"
    return (error.strerror or str(error)).lower()


def unreadable_reason(path: str | Path) -> str | None:
    """Why `path` cannot be read as a program ("no such file", "it is a directory", ...); None for a regular file."""
    try:
        mode = os.stat(path).st_mode
    except OSError as error:
        return _why(error)
    return None if stat.S_ISREG(mode) else _kind(mode)


def read_bytes(path: Path) -> bytes:
    """The bytes of the regular file `path` (at most MAX_SOURCE_BYTES + 1 of them); `Unreadable` if not."""
    reason = unreadable_reason(path)
    if reason is not None:
        raise Unreadable(reason)
    try:
        fd = os.open(path, _OPEN_FLAGS)
    except OSError as error:
        raise Unreadable(_why(error)) from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):  # replaced between the stat and the open
            raise Unreadable(_kind(mode))
        chunks, size = [], 0
        while size <= MAX_SOURCE_BYTES:  # the parser refuses a larger program: no need to read more of it
            chunk = os.read(fd, MAX_SOURCE_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)
    except OSError as error:
        raise Unreadable(_why(error)) from None
    finally:
        os.close(fd)


def decode(data: bytes, filename: str, notes: tuple[str, ...] = ()) -> str:
    """`data` as UTF-8 text; a byte that is not UTF-8 is a `CompileError` at its line and column."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        start = exc.start
    line = data.count(b"\n", 0, start) + 1
    line_start = data.rfind(b"\n", 0, start) + 1
    line_end = data.find(b"\n", start)
    line_end = len(data) if line_end < 0 else line_end
    column = len(data[line_start:start].decode("utf-8", errors="replace").expandtabs(1)) + 1
    shown = data[line_start:line_end].rstrip(b"\r").decode("utf-8", errors="replace")
    byte = data[start]
    guess = bytes([byte]).decode("cp1252", errors="replace")
    likely = f" (in Latin-1 or Windows-1252 it is '{guess}')" if guess.isprintable() and guess != "\ufffd" else ""
    raise CompileError(
        f"the file is not UTF-8 text: byte 0x{byte:02X} cannot be decoded{likely}",
        Span(filename, line, column, line, column + 1),
        "save the file as UTF-8 (an editor's encoding setting)",
        shown,
        notes,
    ) from None


def read_program(path: Path) -> str:
    """The text of the program file `path`; `UnreadableProgram` if it cannot be read, a located `CompileError` if not UTF-8."""
    try:
        data = read_bytes(path)
    except Unreadable as why:
        raise UnreadableProgram(path, str(why)) from None
    return decode(data, str(path))

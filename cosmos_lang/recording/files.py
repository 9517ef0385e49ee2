"""Writing a file so that no reader sees half of it and no run silently replaces another's.

Every write goes to a temporary file in the destination's folder (so a crash
or a signal leaves no half file under the final name), which is then
published under its name in one step:

* `Existing.REPLACE`: `os.replace`, an existing file is replaced;
* `Existing.REFUSE`: a hard link, which the kernel refuses if the name is
  taken, so of two processes racing for one name exactly one gets it;
* `Existing.NEXT_FREE`: the same, trying `name.npz`, `name-2.npz`,
  `name-3.npz`, ... until one is free.

Where the file system has no hard links, an empty file created with
`O_EXCL` claims the name instead, and the data replaces it.
"""

from __future__ import annotations

import errno
import os
import secrets
from enum import Enum
from pathlib import Path
from typing import Callable, Iterator

from cosmos_lang.errors import CosmosError

MAX_SIBLINGS = 10_000  # name-2 ... name-10000: past that something is wrong, not busy
_NO_HARD_LINKS = {errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.ENOSYS, errno.EMLINK}


class Existing(Enum):
    """What a write does when a file of that name is there already."""

    REPLACE = "replace"
    REFUSE = "refuse"
    NEXT_FREE = "next free"


class DestinationError(CosmosError):
    """A file cannot be written where asked (a folder in the way, no permission, ...)."""


def blocking_file(path: Path) -> Path | None:
    """The first existing ancestor of `path` that is not a folder (so nothing can be created below it), or None."""
    for parent in reversed(path.parents):
        if parent.exists() and not parent.is_dir():
            return parent
    return None


def check_destination(path: str | Path, what: str, *, existing: Existing = Existing.REPLACE,
                      hint_exists: str | None = None) -> Path:
    """Raise `DestinationError` unless `write_atomically(path, ...)` can succeed; touches nothing lasting.

    `what` names the file in messages ("the recording", "--json"). With `existing=REFUSE`, a file already
    there is an error (`hint_exists` says what to do); the folders missing on the way are created by the write.
    """
    path = Path(path)
    where = f"{what} {path}"
    if path.is_dir():
        raise DestinationError("is a folder", where=where, hint=f"name a file in it, e.g. {path / 'out'}")
    blocker = blocking_file(path)
    if blocker is not None:
        raise DestinationError(f"{blocker} is a file, not a folder: nothing can be written below it", where=where)
    if path.exists() and existing is Existing.REFUSE:
        raise DestinationError("exists already", where=where, hint=hint_exists)
    folder = next(p for p in (path.parent, *path.parent.parents) if p.exists())
    try:  # the one sure test of "may I create a file here": create one
        probe = folder / f".cosmos-probe-{os.getpid()}-{secrets.token_hex(4)}"
        os.close(os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
        probe.unlink()
    except OSError as exc:
        raise DestinationError(f"cannot write in {folder} ({exc.strerror})", where=where) from None
    return path


def write_atomically(path: str | Path, write: Callable[[object], None], *, existing: Existing = Existing.REPLACE) -> Path:
    """Create `path` through `write(binary_file)`, published in one step; returns the name it got.

    With `NEXT_FREE` that may be a sibling (`name-2.ext`, ...). Raises `DestinationError` (the file cannot be
    written, or with `REFUSE` the name is taken); the temporary file is removed whatever happens (a signal too).
    """
    path = Path(path)
    blocker = blocking_file(path)
    if blocker is not None:
        raise DestinationError(f"{blocker} is a file, not a folder: nothing can be written below it", where=str(path))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.parent / f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.part"
        fd = os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)  # the umask applies, as for open()
    except OSError as exc:
        raise DestinationError(f"cannot write here ({exc.strerror})", where=str(path)) from None
    try:
        with os.fdopen(fd, "wb") as out:
            write(out)
            out.flush()
            os.fsync(out.fileno())  # the data is on disk before the name points at it
        return _publish(temporary, path, existing)
    except OSError as exc:
        raise DestinationError(f"cannot write here ({exc.strerror})", where=str(path)) from None
    finally:
        temporary.unlink(missing_ok=True)  # after a link it is a second name; after a replace it is gone


def sibling(path: Path, n: int) -> Path:
    """`name.ext` for n = 1, else `name-n.ext`."""
    return path if n == 1 else path.with_name(f"{path.stem}-{n}{path.suffix}")


def _publish(temporary: Path, path: Path, existing: Existing) -> Path:
    if existing is Existing.REPLACE:
        os.replace(temporary, path)
        return path
    for candidate in _candidates(path, existing):
        try:
            _link_exclusively(temporary, candidate)
            return candidate
        except FileExistsError:
            continue
    if existing is Existing.REFUSE:
        raise DestinationError(f"{path} exists already: not replaced", where=str(path))
    raise DestinationError(f"{MAX_SIBLINGS} files named like this exist already", where=str(path))


def _candidates(path: Path, existing: Existing) -> Iterator[Path]:
    last = 1 if existing is Existing.REFUSE else MAX_SIBLINGS
    return (sibling(path, n) for n in range(1, last + 1))


def _link_exclusively(temporary: Path, name: Path) -> None:
    """Give `temporary`'s data the name `name`, or raise FileExistsError if it is taken (atomic either way)."""
    try:
        os.link(temporary, name)
        return
    except OSError as exc:
        if exc.errno not in _NO_HARD_LINKS:
            raise
    os.close(os.open(name, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))  # claim the name (FileExistsError if taken)
    os.replace(temporary, name)

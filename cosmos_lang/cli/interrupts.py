"""The signals that stop a command, made into one exception: `Interrupted`.

SIGINT (Ctrl-C), SIGTERM (`kill`, `timeout`, a process manager) and SIGHUP
(the terminal closed) all raise `Interrupted`, a `KeyboardInterrupt`, so each
stops a run the way Ctrl-C does: the executor ends the run as "interrupted",
the recording is written, the command exits 130. Left alone, Python would turn
only SIGINT into an exception; SIGTERM and SIGHUP would end the process on the
spot and write nothing.

A signal the process inherited as ignored stays ignored (`nohup` ignores
SIGHUP, a non-interactive shell's `&` ignores SIGINT), as Python itself does
for SIGINT.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


def signal_name(signum: int) -> str:
    """How a message names the signal: "Ctrl-C" for SIGINT, else its name ("SIGTERM")."""
    return "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name


class Interrupted(KeyboardInterrupt):
    """A signal asked the command to stop; `str()` names it ("Ctrl-C", "SIGTERM", "SIGHUP")."""

    def __init__(self, signum: int):
        super().__init__(signal_name(signum))
        self.signum = signum


@dataclass
class Received:
    """The first stopping signal received while `interrupts()` was in force (None: none yet)."""

    signum: int | None = None
    previous: dict = field(default_factory=dict)  # signal -> the handler it had before

    @property
    def name(self) -> str:
        return "Ctrl-C" if self.signum is None else signal_name(self.signum)

    def release(self, *signums: int) -> None:
        """Give these signals their previous handlers back now (a command that must not take them as Ctrl-C)."""
        for signum in signums:
            if signum in self.previous:
                signal.signal(signum, self.previous.pop(signum))


@contextmanager
def interrupts() -> Iterator[Received]:
    """Within the block, SIGINT, SIGTERM and SIGHUP raise `Interrupted`; the previous handlers come back after.

    Outside the main thread (where Python cannot set handlers) it changes nothing.
    """
    received = Received()

    def handler(signum, _frame):
        if received.signum is None:
            received.signum = signum
        raise Interrupted(signum)

    if threading.current_thread() is threading.main_thread():
        for signum in SIGNALS:
            current = signal.getsignal(signum)
            if current is signal.SIG_IGN or current is None:  # ignored on purpose, or set outside Python: keep it
                continue
            received.previous[signum] = signal.signal(signum, handler)
    try:
        yield received
    finally:
        received.release(*list(received.previous))

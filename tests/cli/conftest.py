"""`cosmos_child`: a `cosmos` subprocess, and waiting for a line it prints instead of sleeping.

A test that must act while the process is at a given point (send a signal
during a run, during start-up, while a server serves) waits for the line the
process prints there, with a generous deadline: on a busy machine a start-up
that takes 3 s on a quiet one can take a minute, and a cold numba compile
several. Output is read by one thread per stream, so a wait never blocks on a
child that has gone quiet or has exited; if it exits or the deadline passes
first, the test fails with everything the child printed.
"""

from __future__ import annotations

import re
import subprocess
import sys
import threading
import time

import pytest

DEADLINE_S = 600.0  # [s] for a line to come: a cold compile on a machine busy with other work, with margin

# A child of pytest may inherit SIGINT ignored (as under `&` in a shell), and an ignored SIGINT stays ignored
# (cli/interrupts.py): give the child Python's default handler, as a terminal would, then run `cosmos`.
BOOTSTRAP = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); sys.argv[0] = 'cosmos'; "
             "from cosmos_lang.cli.main import main; raise SystemExit(main())")


class CosmosChild:
    """`cosmos *argv` as a child process with its stdout and stderr read line by line as they come."""

    def __init__(self, *argv: str, cwd=None, env=None, python_flags: tuple[str, ...] = (), stdin=subprocess.DEVNULL):
        self.proc = subprocess.Popen([sys.executable, *python_flags, "-c", BOOTSTRAP, *map(str, argv)],
                                     stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, cwd=cwd, env=env)
        self.pid = self.proc.pid
        self.lines: dict[str, list[str]] = {"stdout": [], "stderr": []}
        self._closed: set[str] = set()
        self._changed = threading.Condition()
        self._readers = [threading.Thread(target=self._read, args=(name, getattr(self.proc, name)), daemon=True)
                         for name in self.lines]
        for reader in self._readers:
            reader.start()

    def _read(self, name: str, stream) -> None:
        for line in stream:
            with self._changed:
                self.lines[name].append(line.rstrip("\n"))
                self._changed.notify_all()
        with self._changed:
            self._closed.add(name)
            self._changed.notify_all()

    def wait_for(self, pattern: str, stream: str = "stdout", timeout_s: float = DEADLINE_S) -> re.Match:
        """The first line of `stream` so far or to come that matches the regex `pattern`.

        Fails the test if the stream closes (the child exited) or `timeout_s` passes first.
        """
        regex, deadline, seen = re.compile(pattern), time.monotonic() + timeout_s, 0
        with self._changed:
            while True:
                for line in self.lines[stream][seen:]:
                    if match := regex.search(line):
                        return match
                seen = len(self.lines[stream])
                if stream in self._closed:
                    pytest.fail(f"{pattern!r} never came on {stream}: the child exited ({self.proc.wait()})\n{self.output()}")
                left = deadline - time.monotonic()
                if left <= 0:
                    pytest.fail(f"{pattern!r} did not come on {stream} within {timeout_s:g} s\n{self.output()}")
                self._changed.wait(left)

    def send_signal(self, signum: int) -> None:
        self.proc.send_signal(signum)

    def finish(self, timeout_s: float = DEADLINE_S) -> tuple[int, str, str]:
        """Wait for the child to exit; its exit code, stdout and stderr."""
        code = self.proc.wait(timeout=timeout_s)
        for reader in self._readers:
            reader.join(timeout=timeout_s)
        return code, "\n".join(self.lines["stdout"]), "\n".join(self.lines["stderr"])

    def output(self) -> str:
        return "--- stdout\n" + "\n".join(self.lines["stdout"][-40:]) + "\n--- stderr\n" + "\n".join(self.lines["stderr"][-40:])

    def close(self) -> None:
        """Kill the child if it still runs (a failed test must not leave it behind)."""
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        for reader in self._readers:  # they stop at the end of the streams, which the child's exit closes
            reader.join(timeout=60)


@pytest.fixture
def cosmos_child():
    """A factory: `cosmos_child("run", "prog.cos", ...)` starts `cosmos run prog.cos ...`; all are ended after the test."""
    children: list[CosmosChild] = []

    def start(*argv: str, **options) -> CosmosChild:
        child = CosmosChild(*argv, **options)
        children.append(child)
        return child

    yield start
    for child in children:
        child.close()

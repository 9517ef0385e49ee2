"""`cli.interrupts`: SIGINT, SIGTERM and SIGHUP as one exception, in force only inside the block."""

from __future__ import annotations

import os
import signal
import threading

import pytest

from cosmos_lang.cli.interrupts import Interrupted, interrupts


@pytest.mark.parametrize("signum, name", [(signal.SIGINT, "Ctrl-C"), (signal.SIGTERM, "SIGTERM"), (signal.SIGHUP, "SIGHUP")])
def test_each_stopping_signal_raises_interrupted_naming_it(signum, name):
    # A signal inherited ignored (the suite run under nohup, or `&` in a shell) stays ignored inside
    # `interrupts()` (the next test): give it Python's default first, as a terminal would, or the
    # signal would be dropped and signal.pause() below would wait for ever.
    inherited = signal.getsignal(signum)
    if inherited is signal.SIG_IGN:
        signal.signal(signum, signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL)
    try:
        _raises_interrupted_naming_it(signum, name)
    finally:
        signal.signal(signum, inherited)


def _raises_interrupted_naming_it(signum, name):
    before = signal.getsignal(signum)
    with interrupts() as received:
        with pytest.raises(Interrupted) as stop:
            os.kill(os.getpid(), signum)
            signal.pause()  # not reached: the handler raises as soon as the signal is taken
    assert str(stop.value) == name and stop.value.signum == signum and isinstance(stop.value, KeyboardInterrupt)
    assert received.signum == signum and received.name == name
    assert signal.getsignal(signum) is before


def test_a_signal_ignored_on_purpose_stays_ignored():
    before = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as under nohup
    try:
        with interrupts() as received:
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGHUP)  # nothing happens
        assert received.signum is None
    finally:
        signal.signal(signal.SIGHUP, before)


def test_outside_the_main_thread_nothing_changes():
    seen = []

    def worker():
        before = signal.getsignal(signal.SIGTERM)
        with interrupts():
            seen.append(signal.getsignal(signal.SIGTERM) is before)

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    assert seen == [True]

"""agents/interrupt.py: a SIGINT swallowed where it landed still stops training."""

from __future__ import annotations

import os
import signal

import pytest

from agents.interrupt import InterruptWatch, RaiseOnInterrupt


@pytest.fixture
def default_sigint():
    """Python's own SIGINT handler for the test (xdist workers run with SIGINT ignored)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def _swallowing(fn):
    """Like a cffi finaliser: any exception inside is lost."""
    try:
        fn()
    except BaseException:  # what the C side does
        pass


def test_a_swallowed_sigint_is_raised_at_the_next_step(default_sigint) -> None:
    with InterruptWatch() as watch:
        callback = RaiseOnInterrupt(watch)
        assert callback._on_step() is True  # nothing yet
        _swallowing(lambda: os.kill(os.getpid(), signal.SIGINT))
        assert watch.requested
        with pytest.raises(KeyboardInterrupt):
            callback._on_step()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


def test_a_plain_sigint_still_raises_where_it_lands(default_sigint) -> None:
    with InterruptWatch() as watch, pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
    assert watch.requested


def test_an_ignored_sigint_stays_ignored() -> None:
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with InterruptWatch() as watch:
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert not watch.requested
    finally:
        signal.signal(signal.SIGINT, previous)

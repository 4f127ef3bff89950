"""Ctrl-C that cannot get lost during training.

Python raises ``KeyboardInterrupt`` wherever the main thread is when SIGINT arrives; when that
is inside a callback that C code runs and whose exceptions it ignores (a cffi ``ffi.gc``
finaliser, such as the one pymunk runs when an old world's body is garbage collected during an
evaluation's resets), the exception is printed as "Exception ignored" and lost, and training
would go on. :class:`InterruptWatch` remembers every SIGINT, and :class:`RaiseOnInterrupt`
raises it again at the next training step (after an evaluation in progress has finished), so
`mobrob train` always stops and saves.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType, TracebackType
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["InterruptWatch", "RaiseOnInterrupt"]


class InterruptWatch:
    """Context manager: while active, SIGINT sets :attr:`requested` and raises
    ``KeyboardInterrupt`` (as Python's own handler does). Installed only in the main thread
    and only over Python's default handler (a process that ignores SIGINT keeps ignoring it).
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None
        self._installed = False

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True
        raise KeyboardInterrupt

    def __enter__(self) -> InterruptWatch:
        if (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        ):
            self._previous = signal.signal(signal.SIGINT, self._handler)
            self._installed = True
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False


class RaiseOnInterrupt(BaseCallback):
    """Raises ``KeyboardInterrupt`` at the next training step once ``watch`` saw a SIGINT (in
    case the first one was swallowed; see the module docstring)."""

    def __init__(self, watch: InterruptWatch) -> None:
        super().__init__()
        self.watch = watch

    def _on_step(self) -> bool:
        if self.watch.requested:
            raise KeyboardInterrupt
        return True

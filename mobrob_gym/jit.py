"""The one way this package compiles numerical loops: ``numba.njit`` with fixed settings.

Used for the per-step hot loops whose numpy versions spend most of their time in call overhead
on small arrays (the MCL scan likelihood and weight normalisation, the pose summary, systematic
resampling, the scanner's ray casting). Every kernel has a numpy twin or reference that a test
compares it with.

Settings, and why:

- ``cache=True``: compiled machine code is kept on disk beside the sources (or in
  ``NUMBA_CACHE_DIR``), so only the first process on a machine pays the compile (about a
  second per kernel; ``benchmarks/bench_jit.py`` measures it); later processes load it in
  milliseconds.
- ``fastmath=False``: IEEE arithmetic, so results do not depend on how LLVM reorders sums:
  same seed, same episode, bit for bit, on one machine.
- ``error_model="numpy"``: division by zero gives inf/NaN as in numpy instead of raising.
- ``nogil=True``: threads may run kernels side by side.

Set ``NUMBA_DISABLE_JIT=1`` to run the kernels as plain Python (slow; for debugging).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba

__all__ = ["inline_kernel", "kernel"]

F = TypeVar("F", bound=Callable[..., Any])


def kernel(fn: F) -> F:
    """Compile ``fn`` with this package's numba settings (see the module docstring)."""
    return numba.njit(cache=True, fastmath=False, error_model="numpy", nogil=True)(fn)


def inline_kernel(fn: F) -> F:
    """:func:`kernel`, and inlined into the kernels that call it (numba's ``inline="always"``,
    at the level of numba's IR): for small per-element helpers in hot loops, where a call
    costs as much as the work; still callable from Python."""
    settings = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}
    return numba.njit(inline="always", **settings)(fn)

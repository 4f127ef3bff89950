"""The one way this package compiles numerical loops: ``numba.njit`` with fixed settings.

Used for the per-step hot loops whose numpy versions spend most of their time in call overhead
on small arrays (the MCL scan likelihood and weight normalisation, the pose summary, systematic
resampling, the scanner's ray casting). Every kernel has a numpy twin or reference that a test
compares it with.

Settings, and why:

- ``cache=True``: compiled machine code is kept on disk beside the sources (or in
  ``NUMBA_CACHE_DIR``), so only the first process on a machine pays the compile (about a
  second per kernel; ``benchmarks/bench_jit.py`` measures it); later processes load it in
  milliseconds. A cached kernel is valid while **all the package's kernel modules** are
  unchanged (a hash of every module that imports this one), not only its own file, as numba
  checks by default: kernels call (and inline) kernels of other modules, and numba would
  otherwise keep a stale copy of a caller when only a callee's file changed. (So a constant
  a kernel reads must live in a kernel module too; editing any other module recompiles
  nothing.)
- ``fastmath=False``: IEEE arithmetic, so results do not depend on how LLVM reorders sums:
  same seed, same episode, bit for bit, on one machine.
- ``error_model="numpy"``: division by zero gives inf/NaN as in numpy instead of raising.
- ``nogil=True``: threads may run kernels side by side.

Set ``NUMBA_DISABLE_JIT=1`` to run the kernels as plain Python (slow; for debugging).
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import caching

__all__ = ["inline_kernel", "kernel", "package_stamp"]

_PACKAGE = Path(__file__).resolve().parent


_MARK = b"mobrob_gym.jit import"  # how a kernel module starts using this one


@functools.cache
def package_stamp(root: Path = _PACKAGE) -> str:
    """A hash of the kernel modules under ``root`` (the ``.py`` files that import this one,
    and this one: names and contents): the source stamp of this package's cached kernels
    (see the module docstring); computed once per process."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if _MARK in text or path.name == "jit.py":
            h.update(path.relative_to(root).as_posix().encode())
            h.update(text)
    return h.hexdigest()


class _PackageStamp:
    """Numba cache locators for this package's functions, stamped by :func:`package_stamp`."""

    def get_source_stamp(self) -> str:
        return package_stamp()

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if not Path(py_file).resolve().is_relative_to(_PACKAGE):
            return None  # not ours: numba's own locators take it
        return super().from_function(py_func, py_file)  # type: ignore[misc]


class _UserDirLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR`` set: there."""


class _InTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """Else beside the sources (``__pycache__``)."""


for _locator in (_InTreeLocator, _UserDirLocator):  # ahead of numba's, in its usual order
    if _locator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, _locator)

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

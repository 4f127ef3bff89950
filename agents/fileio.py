"""Atomic file writes: write to a temporary file beside the target, then ``os.replace``.

A reader (or a resumed run) never sees a half-written model, checkpoint or report: the target
is either the old complete file or the new complete one, even if the process dies mid-write.
"""

from __future__ import annotations

import io
import json
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_save_model",
    "atomic_save_pickle",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (parent folders are created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def _json_safe(obj: Any) -> Any:
    """NaN and infinities become None (JSON has no NaN); numpy scalars become Python ones."""
    if isinstance(obj, dict):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item) and getattr(obj, "ndim", 1) == 0:
        obj = obj.item()
    if isinstance(obj, float) and (obj != obj or obj in (float("inf"), float("-inf"))):
        return None
    return obj


def atomic_write_json(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented, strictly valid JSON (NaN -> null) atomically."""
    text = json.dumps(_json_safe(data), indent=2, allow_nan=False)
    return atomic_write_text(path, text + "\n")


def atomic_save_model(model: Any, path: str | Path) -> Path:
    """Save a stable-baselines3 model to ``path`` (a .zip) atomically."""
    buf = io.BytesIO()
    model.save(buf)
    return atomic_write_bytes(path, buf.getvalue())


def atomic_save_pickle(obj: Any, path: str | Path) -> Path:
    """Pickle ``obj`` (e.g. a VecNormalize, which drops its venv when pickled) atomically."""
    return atomic_write_bytes(path, pickle.dumps(obj))

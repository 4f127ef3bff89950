"""Where a pose is along a path, step by step: arc length, offset, heading error, progress."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle

__all__ = ["PathTracker"]


class PathTracker:
    """Follows one pose (true or estimated) along a path with hinted, windowed projection.

    ``progress`` [m] is the distance travelled along the path since the start, unwrapped on
    closed paths (one lap = ``path.length``), so "completed" means the same on open and closed
    paths. ``update`` returns the progress made since the previous call [m].

    Args:
        path: a :class:`mobrob_gym.paths.Path`.
        pose: the first pose (x, y, theta) [m, m, rad].
        s_hint: where to search first [m]; None searches the whole path.
        progress: progress to start from [m] (kept across a kidnapping).
    """

    def __init__(
        self, path: Any, pose: Any, s_hint: float | None = None, progress: float | None = None
    ) -> None:
        self.path = path
        s, offset, heading = path.project(np.asarray(pose[:2], dtype=np.float64), s_hint=s_hint)
        self.s = float(s)
        self.offset = float(offset)
        self.heading_error = float(wrap_angle(float(heading) - float(pose[2])))
        if progress is None:
            length = path.length
            progress = self.s - length if path.closed and self.s > 0.5 * length else self.s
        self.progress = float(progress)

    def update(self, pose: Any) -> float:
        """Project ``pose`` near the previous arc length; return the progress made [m]. A
        non-finite position raises ``ValueError``."""
        path = self.path
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"project: point ({x}, {y}) is not finite")
        s, offset, heading = path.project_point(x, y, self.s)
        ds = s - self.s
        if path.closed:
            half = 0.5 * path.length
            ds = (ds + half) % path.length - half
        self.s = s
        self.offset = offset
        self.heading_error = wrap_angle(heading - th)
        self.progress += ds
        return ds

    def completed(self, tolerance: float) -> bool:
        """True once the progress is within ``tolerance`` [m] of the path length."""
        return self.progress >= self.path.length - tolerance

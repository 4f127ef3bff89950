"""Validation of waypoint lists: every error says what is wrong and at which index."""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np

__all__ = ["REPEAT_TOL", "validate_waypoints"]

REPEAT_TOL = 1e-9  # [m] consecutive waypoints closer than this count as repeated


def _is_number(v: Any) -> bool:
    return isinstance(v, Real | np.integer | np.floating) and not isinstance(v, bool | np.bool_)


def validate_waypoints(
    waypoints: Any, *, closed: bool = False, where: str = "waypoints"
) -> np.ndarray:
    """``waypoints`` as a float (N, 2) array [m], checked.

    Raises ``ValueError`` (naming ``where`` and the index) for: not a sequence of (x, y)
    pairs of numbers, fewer than 2 points (3 for ``closed``), NaN/inf, or a point repeating
    the one before it. For ``closed`` paths a last point equal to the first one is accepted
    and dropped (the loop closes by itself).
    """
    if isinstance(waypoints, np.ndarray) and waypoints.dtype.kind in "iuf":
        pts = np.array(waypoints, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(
                f"{where} must be an (N, 2) array of (x, y) [m], got shape {pts.shape}"
            )
    else:
        if isinstance(waypoints, str | bytes) or not hasattr(waypoints, "__len__"):
            raise ValueError(
                f"{where} must be a list of [x, y] pairs [m], got {type(waypoints).__name__}: "
                f"{waypoints!r}"
            )
        rows = []
        for i, p in enumerate(waypoints):
            if (
                isinstance(p, str | bytes)
                or not hasattr(p, "__len__")
                or len(p) != 2
                or not all(_is_number(v) for v in p)
            ):
                raise ValueError(f"{where}[{i}] must be a pair of numbers [x, y] [m], got {p!r}")
            rows.append((float(p[0]), float(p[1])))
        pts = np.array(rows, dtype=np.float64).reshape(-1, 2)
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{where}[{i}] is not finite: {pts[i].tolist()} (NaN or inf)")
    need = 3 if closed else 2
    if closed and len(pts) >= 2 and math.dist(pts[0], pts[-1]) < REPEAT_TOL:
        pts = pts[:-1]
    if len(pts) < need:
        kind = "a closed" if closed else "a"
        raise ValueError(f"{where}: {kind} path needs at least {need} waypoints, got {len(pts)}")
    gaps = np.hypot(*np.diff(pts, axis=0).T)
    rep = gaps < REPEAT_TOL
    if rep.any():
        i = int(np.argmax(rep)) + 1
        raise ValueError(
            f"{where}[{i}] repeats {where}[{i - 1}] ({pts[i].tolist()}); remove the duplicate"
        )
    return pts

"""Named tracks for a small robot: ``make_track(name, scale=1.0, corridor=0.5)``.

Every track starts at the origin heading +x: ``path.point_at(0) == (0, 0)`` and
``path.heading_at(0) == 0``. ``scale`` multiplies every length (radii included); the
corridor half-width is given separately. At ``scale = 1``:

| name           | kind         | closed | length [m]         | shape                             |
|----------------|--------------|--------|--------------------|-----------------------------------|
| line           | polyline     | no     | 8                  | straight along +x                 |
| square         | polyline     | yes    | 16                 | side 4, counter-clockwise         |
| rounded_square | arcs         | yes    | 8 + 2 pi ~ 14.28   | side 4, corner radius 1           |
| circle         | arcs         | yes    | 4 pi ~ 12.57       | radius 2, centre (0, 2), 8 arcs   |
| figure_eight   | lines + arcs | yes    | ~ 21.29            | loops r 1.5 around (2, -1.5) and  |
|                |              |        |                    | (-2, 1.5); legs cross at 0        |
| s_curve        | lines + arcs | no     | 2 + 3 pi ~ 11.42   | two opposite half turns, r 1.5    |
| zigzag         | polyline     | no     | 2 + 6 sqrt2 ~ 10.49| sharp 45 / 90 deg corners         |
| slalom         | spline       | no     | ~ 13.37            | 4 gates at +-0.5, min radius ~1   |
| hairpin        | lines + arc  | no     | 8 + pi ~ 11.14     | 180 deg left turn, radius 1       |

Vertices: polyline corners, arc/line joins (the circle's 8 arc joins), spline waypoints.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from mobrob_gym.config import check_nonneg, check_positive, closest_key_hint
from mobrob_gym.paths.builders import chain_path, fillet_path, polyline_path, spline_path
from mobrob_gym.paths.path import Path

__all__ = ["TRACK_NAMES", "make_track"]

_PI = math.pi


def _line(k: float, **kw: Any) -> Path:
    return polyline_path([[0.0, 0.0], [8.0 * k, 0.0]], **kw)


def _square_pts(k: float) -> np.ndarray:
    return 4.0 * k * np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _square(k: float, **kw: Any) -> Path:
    return polyline_path(_square_pts(k), closed=True, **kw)


def _rounded_square(k: float, **kw: Any) -> Path:
    # Corner arcs of radius 1: shift the waypoints so the start (end of the arc at waypoint 0)
    # lies at the origin.
    return fillet_path(_square_pts(k) - [1.0 * k, 0.0], 1.0 * k, closed=True, **kw)


def _circle(k: float, **kw: Any) -> Path:
    return chain_path((0.0, 0.0, 0.0), [("arc", 2.0 * k, _PI / 4)] * 8, closed=True, **kw)


def _figure_eight(k: float, **kw: Any) -> Path:
    # Loops of radius r around (+-c, 0) in the unrotated frame, joined by two straight legs
    # crossing at the origin; the chain starts along the first leg, rotated to heading +x.
    r, c = 1.5 * k, 2.5 * k
    alpha = math.asin(r / c)
    leg = c * math.cos(alpha)
    turn = _PI + 2.0 * alpha
    pieces = [
        ("line", leg),
        ("arc", r, -turn),
        ("line", 2.0 * leg),
        ("arc", r, turn),
        ("line", leg),
    ]
    return chain_path((0.0, 0.0, 0.0), pieces, closed=True, **kw)


def _s_curve(k: float, **kw: Any) -> Path:
    r = 1.5 * k
    pieces = [("line", 1.0 * k), ("arc", r, _PI), ("arc", r, -_PI), ("line", 1.0 * k)]
    return chain_path((0.0, 0.0, 0.0), pieces, **kw)


def _zigzag(k: float, **kw: Any) -> Path:
    pts = [[0, 0], [1, 0], [2.5, 1.5], [4, 0], [5.5, 1.5], [7, 0], [8, 0]]
    return polyline_path(k * np.asarray(pts, dtype=float), **kw)


def _slalom(k: float, **kw: Any) -> Path:
    pts = [[0, 0], [1, 0], [2.5, 0.5], [5, -0.5], [7.5, 0.5], [10, -0.5], [11.5, 0], [12.5, 0]]
    return spline_path(k * np.asarray(pts, dtype=float), start_heading=0.0, end_heading=0.0, **kw)


def _hairpin(k: float, **kw: Any) -> Path:
    pieces = [("line", 4.0 * k), ("arc", 1.0 * k, _PI), ("line", 4.0 * k)]
    return chain_path((0.0, 0.0, 0.0), pieces, **kw)


_BUILDERS: dict[str, Callable[..., Path]] = {
    "line": _line,
    "square": _square,
    "rounded_square": _rounded_square,
    "circle": _circle,
    "figure_eight": _figure_eight,
    "s_curve": _s_curve,
    "zigzag": _zigzag,
    "slalom": _slalom,
    "hairpin": _hairpin,
}

TRACK_NAMES: tuple[str, ...] = tuple(_BUILDERS)


def make_track(name: str, scale: float = 1.0, corridor: float = 0.5) -> Path:
    """The named track ``name`` (one of ``TRACK_NAMES``), every length times ``scale``,
    with corridor half-width ``corridor`` [m]. Unknown names raise ``ValueError`` naming the
    closest one."""
    if not isinstance(name, str) or name not in _BUILDERS:
        raise ValueError(f"unknown track {name!r}" + closest_key_hint(str(name), TRACK_NAMES))
    k = check_positive("scale", scale)
    corridor = check_nonneg("corridor", corridor, "m")
    path = _BUILDERS[name](k, corridor=corridor, name=name)
    path._spec = {"name": name, "scale": k, "corridor": corridor}
    return path

"""Paths from waypoints or from turtle-style pieces: polylines, filleted polylines, splines.

- ``polyline_path``: straight lines between waypoints (sharp corners).
- ``fillet_path``: the polyline with every corner rounded by a circular arc of ``radius``
  tangent to both legs (C1: position and heading continuous).
- ``spline_path``: one C2 cubic spline through the waypoints (see ``spline.py``).
- ``chain_path``: a start pose and pieces ``("line", length)`` / ``("arc", radius, angle)``
  (angle > 0 turns left) laid end to end; C1 by construction.

Each returns a :class:`Path` whose ``to_spec()`` is the (normalised) description, so it can be
saved and rebuilt by ``path_from_spec``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mobrob_gym.config import check_finite, check_nonneg, check_positive
from mobrob_gym.paths.path import Path, Segment
from mobrob_gym.paths.segments import ArcSegment, LineSegment, as_point
from mobrob_gym.paths.spline import SplineSegment
from mobrob_gym.paths.waypoints import validate_waypoints

__all__ = ["chain_path", "fillet_path", "max_fillet_radii", "polyline_path", "spline_path"]

_STRAIGHT = 1e-12  # [rad] turns smaller than this are treated as no corner


def polyline_path(
    waypoints: Any, *, closed: bool = False, corridor: float = 0.5, **path_kw: Any
) -> Path:
    """Straight lines through ``waypoints`` (N, 2) [m]; ``closed`` adds the closing leg."""
    pts = validate_waypoints(waypoints, closed=closed)
    starts = pts if closed else pts[:-1]
    ends = np.vstack([pts[1:], pts[:1]]) if closed else pts[1:]
    segs = [LineSegment(a, b) for a, b in zip(starts, ends, strict=True)]
    spec = {
        "kind": "polyline",
        "waypoints": pts.tolist(),
        "closed": closed,
        "corridor": check_nonneg("corridor", corridor, "m"),
    }
    return Path(segs, closed=closed, corridor=corridor, spec=spec, **path_kw)


def _corners(pts: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leg unit directions (E, 2), leg lengths (E,), signed turn (N,) at each waypoint [rad]
    (0 at the open ends)."""
    ends = np.vstack([pts[1:], pts[:1]]) if closed else pts[1:]
    legs = ends - (pts if closed else pts[:-1])
    lengths = np.hypot(legs[:, 0], legs[:, 1])
    d = legs / lengths[:, None]
    turn = np.zeros(len(pts))
    idx = np.arange(len(pts)) if closed else np.arange(1, len(pts) - 1)
    d_in, d_out = d[idx - 1], d[idx % len(d)]
    turn[idx] = np.arctan2(
        d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0], np.sum(d_in * d_out, axis=1)
    )
    return d, lengths, turn


def max_fillet_radii(waypoints: Any, *, closed: bool = False) -> np.ndarray:
    """The largest fillet radius [m] that fits at each waypoint (inf where there is no turn):
    the two tangent lengths ``r tan(|turn| / 2)`` on each leg must fit in the leg."""
    pts = validate_waypoints(waypoints, closed=closed)
    _, lengths, turn = _corners(pts, closed)
    tan_half = np.tan(0.5 * np.abs(turn))
    n = len(pts)
    # Leg e runs from waypoint e to waypoint e + 1 (mod n when closed).
    leg_need = tan_half[: len(lengths)] + tan_half[(np.arange(len(lengths)) + 1) % n]
    with np.errstate(divide="ignore"):
        leg_rmax = np.where(leg_need > 0, lengths / np.where(leg_need > 0, leg_need, 1.0), np.inf)
    rmax = np.full(n, np.inf)
    for i in range(n):
        if abs(turn[i]) <= _STRAIGHT:
            continue
        legs = [e for e in (i - 1, i) if 0 <= e < len(lengths) or closed]
        rmax[i] = min(leg_rmax[e % len(lengths)] for e in legs)
    return rmax


def fillet_path(
    waypoints: Any, radius: float, *, closed: bool = False, corridor: float = 0.5, **path_kw: Any
) -> Path:
    """The polyline through ``waypoints`` with each corner replaced by an arc of ``radius``
    [m] tangent to both legs (C1).

    A closed path starts where the arc at waypoint 0 ends, on the leg towards waypoint 1 (at
    waypoint 0 itself when the path does not turn there). Raises ``ValueError`` naming the
    corner and the largest radius that fits there when ``radius`` is too large, or when a
    corner turns back on itself.
    """
    r = check_positive("radius", radius, "m")
    pts = validate_waypoints(waypoints, closed=closed)
    d, lengths, turn = _corners(pts, closed)
    n = len(pts)
    for i in np.flatnonzero(np.abs(turn) > math.pi - 1e-9):
        raise ValueError(
            f"waypoints[{i}] {pts[i].tolist()}: the path turns back on itself there "
            f"(turn {math.degrees(turn[i]):.1f} deg); no arc can round that corner"
        )
    rmax = max_fillet_radii(pts, closed=closed)
    too_big = np.flatnonzero(rmax < r * (1.0 - 1e-12))
    if len(too_big):
        i = int(too_big[0])
        raise ValueError(
            f"radius {r} [m] is too large for the corner at waypoints[{i}] {pts[i].tolist()} "
            f"(turn {math.degrees(turn[i]):.1f} deg): the largest radius that fits there is "
            f"{rmax[i]:.6g} m"
        )
    tl = r * np.tan(0.5 * np.abs(turn))  # tangent length at each waypoint [m]
    segs: list[Segment] = []
    for e in range(len(lengths)):
        j = (e + 1) % n
        a = pts[e] + tl[e] * d[e]
        b = pts[j] - tl[j] * d[e]
        if lengths[e] - tl[e] - tl[j] > 1e-9:
            segs.append(LineSegment(a, b))
        if abs(turn[j]) > _STRAIGHT and (closed or j < n - 1):
            heading = math.atan2(d[e, 1], d[e, 0])
            segs.append(ArcSegment.from_start(b, heading, r, float(turn[j])))
    spec = {
        "kind": "arcs",
        "waypoints": pts.tolist(),
        "radius": r,
        "closed": closed,
        "corridor": check_nonneg("corridor", corridor, "m"),
    }
    return Path(segs, closed=closed, corridor=corridor, spec=spec, **path_kw)


def spline_path(
    waypoints: Any,
    *,
    closed: bool = False,
    corridor: float = 0.5,
    start_heading: float | None = None,
    end_heading: float | None = None,
    ds: float = 0.05,
    **path_kw: Any,
) -> Path:
    """One cubic spline through ``waypoints`` [m] (periodic when ``closed``), optionally with
    the start/end tangent headings [rad] of an open spline fixed."""
    seg = SplineSegment(
        waypoints, closed=closed, start_heading=start_heading, end_heading=end_heading, ds=ds
    )
    spec: dict[str, Any] = {
        "kind": "spline",
        "waypoints": seg.waypoints.tolist(),
        "closed": closed,
        "corridor": check_nonneg("corridor", corridor, "m"),
    }
    if start_heading is not None:
        spec["start_heading"] = float(start_heading)
    if end_heading is not None:
        spec["end_heading"] = float(end_heading)
    return Path([seg], closed=closed, corridor=corridor, spec=spec, **path_kw)


def chain_path(
    start: Sequence[float],
    pieces: Sequence[Sequence[Any]],
    *,
    closed: bool = False,
    corridor: float = 0.5,
    **path_kw: Any,
) -> Path:
    """Lay ``pieces`` end to end from ``start = (x, y, heading)`` [m, m, rad].

    A piece is ``("line", length)`` [m] or ``("arc", radius, angle)`` [m, rad] (angle > 0
    turns left). A ``closed`` chain must end where it started.
    """
    if len(start) != 3:
        raise ValueError(f"chain_path start must be (x, y, heading), got {start!r}")
    x, y = as_point("chain_path start", start[:2])
    h = check_finite("chain_path start heading", start[2], "rad")
    segs: list[Segment] = []
    for i, piece in enumerate(pieces):
        kind = piece[0] if len(piece) else None
        if kind == "line" and len(piece) == 2:
            length = check_positive(f"pieces[{i}] length", piece[1], "m")
            seg: Segment = LineSegment((x, y), (x + length * math.cos(h), y + length * math.sin(h)))
        elif kind == "arc" and len(piece) == 3:
            seg = ArcSegment.from_start((x, y), h, piece[1], piece[2])
            h += float(piece[2])
        else:
            raise ValueError(
                f"pieces[{i}] must be ('line', length) or ('arc', radius, angle), got {piece!r}"
            )
        segs.append(seg)
        x, y = (float(v) for v in seg.end)
    return Path(segs, closed=closed, corridor=corridor, **path_kw)

"""Geometry behind the maps: distances to segments, even-odd rings, outlines of a centre line.

- :func:`point_segment_distance`: distance from points to the nearest of many segments;
- rings (closed polygons ``(K, 2)`` [m], first vertex not repeated): :func:`ring_edges`,
  :func:`inside_even_odd`, :func:`ring_area`, :func:`simplify_ring` (Ramer-Douglas-Peucker),
  :func:`rect`, :func:`square`; :func:`box_distance` from squares to a point cloud;
- polylines: :func:`centre_line` (a path or array, densely resampled), :func:`segments_of`,
  :func:`sample_segments`, :func:`bounds_around`;
- :func:`offset_rings`: the boundary of the set of points within ``d`` of a centre line (the
  corridor walls of :func:`mobrob_gym.world.map_generators.corridor_map`).

All vectorised numpy (big point-by-segment products chunked, ``_CHUNK`` pairs per block) but
the nearest-segment distance, a compiled loop (``mobrob_gym.jit.kernel``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mobrob_gym.config import check_positive
from mobrob_gym.jit import inline_kernel, kernel

__all__ = [
    "bounds_around",
    "box_distance",
    "centre_line",
    "inside_even_odd",
    "offset_rings",
    "point_segment_distance",
    "rect",
    "ring_area",
    "ring_edges",
    "sample_segments",
    "segments_of",
    "simplify_ring",
    "square",
]

_CHUNK = 1_000_000  # pair entries per vectorised block [-]


# --------------------------------------------------------------------------------------------
# distances, rings, squares


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance ``(M,)`` [m] from each point ``(M, 2)`` to the nearest segment ``(S, 4)``.

    ``inf`` where there are no segments. One compiled pass over points x segments
    (:func:`_nearest_segment_distance`; the numpy expression it replaced is the reference in
    ``tests/world/test_maps.py``).
    """
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    s = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    out = np.full(p.shape[0], np.inf)
    if s.shape[0] == 0 or p.shape[0] == 0:
        return out
    _nearest_segment_distance(p, _segment_rows(s), out)
    return out


def _segment_rows(s: np.ndarray) -> np.ndarray:
    """Segments ``(S, 4)`` as the kernels' rows ``(S, 5)``: ``[ax, ay, ex, ey, 1 / |e|^2]``."""
    ax, ay = s[:, 0], s[:, 1]
    ex, ey = s[:, 2] - ax, s[:, 3] - ay
    ee = ex * ex + ey * ey
    inv_ee = np.divide(1.0, ee, out=np.zeros_like(ee), where=ee > 0)
    return np.ascontiguousarray(np.column_stack((ax, ay, ex, ey, inv_ee)))


@inline_kernel
def segment_sq(px, py, k, j):  # pragma: no cover - compiled
    """Squared distance from ``(px, py)`` to segment row ``k[j]`` (rows as in
    :func:`_distance_to_segments`)."""
    wx = px - k[j, 0]
    wy = py - k[j, 1]
    ex = k[j, 2]
    ey = k[j, 3]
    t = (wx * ex + wy * ey) * k[j, 4]
    t = min(max(t, 0.0), 1.0)
    dx = wx - t * ex
    dy = wy - t * ey
    return dx * dx + dy * dy


@kernel
def _distance_to_segments(px, py, k):  # pragma: no cover - compiled
    """Distance from ``(px, py)`` to the nearest segment of ``k`` (S, 5) rows ``[ax, ay, ex,
    ey, 1 / |e|^2 (0 for a point)]``: start, direction, inverse squared length; NaN for NaN."""
    if px != px or py != py:  # NaN, as numpy's expression gives
        return math.nan
    best = math.inf
    for j in range(k.shape[0]):
        d2 = segment_sq(px, py, k, j)
        if d2 < best:
            best = d2
    return math.sqrt(best)


@kernel
def _nearest_segment_distance(p, k, out):  # pragma: no cover - compiled
    """``out[i]`` = distance from ``p[i]`` to the nearest segment of ``k`` (rows as in
    :func:`_distance_to_segments`)."""
    for i in range(p.shape[0]):
        out[i] = _distance_to_segments(p[i, 0], p[i, 1], k)


def ring_edges(rings: Sequence[np.ndarray]) -> np.ndarray:
    """All edges ``(E, 4)`` of closed rings (last vertex joined to the first)."""
    if not rings:
        return np.zeros((0, 4))
    # each ring beside itself shifted by one vertex (np.roll's values, without its overhead)
    return np.concatenate([np.hstack((r, np.concatenate((r[1:], r[:1])))) for r in rings])


def inside_even_odd(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """``(M,)`` bool: is each point inside an odd number of the rings made of ``edges``?"""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(p.shape[0], dtype=bool)
    if edges.shape[0] == 0:
        return out
    x1, y1, x2, y2 = edges.T
    slope = np.divide(x2 - x1, y2 - y1, out=np.zeros_like(x1), where=y2 != y1)
    step = max(1, _CHUNK // edges.shape[0])
    for i in range(0, p.shape[0], step):
        px, py = p[i : i + step, :1], p[i : i + step, 1:]
        spans = (y1 > py) != (y2 > py)
        cross = spans & (px < x1 + (py - y1) * slope)
        out[i : i + step] = (np.count_nonzero(cross, axis=1) % 2) == 1
    return out


def _rdp(points: np.ndarray, tol: float) -> np.ndarray:
    """Ramer-Douglas-Peucker: indices of the vertices of an open polyline kept within ``tol``."""
    p = np.ascontiguousarray(points, dtype=np.float64)
    keep = np.zeros(p.shape[0], dtype=np.bool_)
    _rdp_keep(p, float(tol), keep)
    return np.flatnonzero(keep)


@kernel
def _rdp_keep(points, tol, keep):  # pragma: no cover - compiled
    """Mark in ``keep`` the vertices Ramer-Douglas-Peucker keeps: split each span at its vertex
    farthest from the chord (the first of equals) while that is more than ``tol`` [m] off."""
    n = points.shape[0]
    keep[0] = True
    keep[n - 1] = True
    stack = np.empty((n + 1, 2), dtype=np.int64)
    stack[0, 0] = 0
    stack[0, 1] = n - 1
    top = 1
    while top > 0:
        top -= 1
        i = stack[top, 0]
        j = stack[top, 1]
        if j <= i + 1:
            continue
        c0 = points[j, 0] - points[i, 0]
        c1 = points[j, 1] - points[i, 1]
        length = math.hypot(c0, c1)
        best = -1.0
        m = i + 1
        for q in range(i + 1, j):
            s0 = points[q, 0] - points[i, 0]
            s1 = points[q, 1] - points[i, 1]
            if length > 0.0:
                d = abs(c0 * s1 - c1 * s0) / length
            else:
                d = math.hypot(s0, s1)
            if d > best:
                best = d
                m = q
        if best > tol:
            keep[m] = True
            stack[top, 0] = i
            stack[top, 1] = m
            stack[top + 1, 0] = m
            stack[top + 1, 1] = j
            top += 2


def simplify_ring(ring: np.ndarray, tol: float) -> np.ndarray:
    """A closed ring simplified within ``tol`` [m] (consecutive duplicates removed first)."""
    step = np.hypot(*(np.roll(ring, -1, axis=0) - ring).T)
    ring = ring[step > 1e-12]
    if ring.shape[0] < 3 or tol <= 0.0:
        return ring
    far = int(np.argmax(np.hypot(*(ring - ring[0]).T)))
    first = ring[: far + 1]
    second = np.vstack((ring[far:], ring[:1]))
    a = first[_rdp(first, tol)]
    b = second[_rdp(second, tol)]
    return np.vstack((a[:-1], b[:-1]))


def ring_area(ring: np.ndarray) -> float:
    """Signed area [m^2] of a ring (positive: counter-clockwise; shoelace formula)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def square(cx: float, cy: float, half: float) -> np.ndarray:
    """Counter-clockwise axis-aligned square ring ``(4, 2)`` [m]: centre ``(cx, cy)``, half side."""
    return rect(cx - half, cy - half, cx + half, cy + half)


def rect(xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
    """Counter-clockwise axis-aligned rectangle ring ``(4, 2)`` [m]."""
    return np.array(((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)))


def box_distance(centres: np.ndarray, halves: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance ``(K,)`` [m] from axis-aligned squares (centre, half side) to a point cloud."""
    if points.shape[0] == 0:
        return np.full(centres.shape[0], np.inf)
    dx = np.maximum(np.abs(points[None, :, 0] - centres[:, :1]) - halves[:, None], 0.0)
    dy = np.maximum(np.abs(points[None, :, 1] - centres[:, 1:]) - halves[:, None], 0.0)
    return np.sqrt((dx * dx + dy * dy).min(axis=1))


# --------------------------------------------------------------------------------------------
# polylines


def centre_line(
    path: Any, ds: float = 0.05, closed: bool | None = None
) -> tuple[np.ndarray, bool, float | None]:
    """``(points (M, 2), closed, corridor)`` of a path or a centre line array.

    A path object is sampled every ``ds`` [m] (``Path.sample`` keeps joins and sharp corners
    as samples); an array is used as given. A closed line is
    returned without repeating its first point; consecutive duplicates are dropped; segments
    longer than ``ds`` are subdivided.
    """
    check_positive("ds", ds, "m")
    corridor = None
    if hasattr(path, "sample"):
        pts = np.asarray(path.sample(ds)[1], dtype=np.float64).reshape(-1, 2)
        closed = bool(path.closed) if closed is None else closed
        corridor = float(path.corridor) if getattr(path, "corridor", None) is not None else None
    else:
        pts = np.asarray(path, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
            raise ValueError(f"a centre line must be an (M >= 2, 2) array [m], got {pts.shape}")
        if closed is None:
            closed = bool(np.allclose(pts[0], pts[-1]))
    if not np.isfinite(pts).all():
        raise ValueError("the centre line contains NaN or inf")
    step = np.hypot(*np.diff(pts, axis=0).T)
    pts = np.vstack((pts[:1], pts[1:][step > 1e-9]))
    if closed and pts.shape[0] > 1 and np.hypot(*(pts[-1] - pts[0])) <= 1e-9:
        pts = pts[:-1]
    if pts.shape[0] < 2:
        raise ValueError("the centre line has fewer than 2 distinct points")
    ends = np.vstack((pts, pts[:1])) if closed else pts
    seg = np.diff(ends, axis=0)
    n_sub = np.maximum(1, np.ceil(np.hypot(*seg.T) / ds).astype(np.int64))
    start = np.repeat(ends[:-1], n_sub, axis=0)
    frac = np.arange(n_sub.sum()) - np.repeat(np.cumsum(n_sub) - n_sub, n_sub)
    dense = start + np.repeat(seg / n_sub[:, None], n_sub, axis=0) * frac[:, None]
    if not closed:
        dense = np.vstack((dense, pts[-1:]))
    return dense, bool(closed), corridor


def segments_of(pts: np.ndarray, closed: bool) -> np.ndarray:
    """Segments ``(M - 1, 4)`` (closed: ``(M, 4)``) [m] joining consecutive points ``(M, 2)``."""
    ends = np.vstack((pts, pts[:1])) if closed else pts
    return np.hstack((ends[:-1], ends[1:]))


def bounds_around(points: np.ndarray, margin: float) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` [m]: the points' bounding box grown by ``margin`` [m]."""
    lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def sample_segments(segs: np.ndarray, h: float = 0.02) -> np.ndarray:
    """Points along segments ``(S, 4)`` [m], ends included, at most ``h`` [m] apart."""
    segs = np.asarray(segs, dtype=np.float64).reshape(-1, 4)
    n = np.ceil(np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]) / h).astype(np.int64)
    n = np.maximum(n, 1) + 1
    k = np.repeat(np.arange(segs.shape[0]), n)
    frac = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / (n[k] - 1)
    return segs[k, :2] + frac[:, None] * (segs[k, 2:] - segs[k, :2])


# --------------------------------------------------------------------------------------------
# the offset outline of a centre line (corridor walls)


def _raw_offset(q: np.ndarray, d: float, arc_step: float) -> np.ndarray:
    """Left offset at ``d`` [m] of the closed polyline ``q`` (vertex-wise, before clipping).

    Outer (right-turn) vertices get round joins, inner ones the miter point where it lies
    within both adjacent segments; tighter inner vertices keep both raw end points, which the
    clipping then removes. An exact reversal (an open path's end) is a half-circle cap.
    """
    seg = np.roll(q, -1, axis=0) - q  # segment j: q[j] -> q[j + 1]
    length = np.hypot(seg[:, 0], seg[:, 1])
    t = seg / length[:, None]
    t_in = np.roll(t, 1, axis=0)  # segment j - 1, arriving at vertex j
    len_in = np.roll(length, 1)
    cross = t_in[:, 0] * t[:, 1] - t_in[:, 1] * t[:, 0]
    dot = np.einsum("ij,ij->i", t_in, t)
    turn = np.arctan2(cross, dot)
    turn[(cross == 0.0) & (dot < 0.0)] = -math.pi  # reversal: cap on the outside
    start = np.arctan2(t_in[:, 0], -t_in[:, 1])  # angle of the incoming left normal
    miter = (turn >= -1e-12) & (
        d * np.tan(np.clip(turn, 0.0, 3.0) / 2) <= np.minimum(len_in, length)
    )
    miter &= turn < 3.0
    outer = (turn < -1e-12) & ~miter
    count = np.where(miter, 1, np.where(outer, np.ceil(-turn / arc_step).astype(np.int64) + 1, 2))
    vert = np.repeat(np.arange(q.shape[0]), count)
    first = np.cumsum(count) - count
    i = np.arange(vert.size) - first[vert]
    frac = np.where(count[vert] > 1, i / np.maximum(count[vert] - 1, 1), 0.5)
    ang = start[vert] + turn[vert] * frac
    radius = np.where(miter[vert], d / np.cos(turn[vert] / 2), d)
    return q[vert] + radius[:, None] * np.column_stack((np.cos(ang), np.sin(ang)))


def _level_crossing(
    inside_from: np.ndarray, outside_to: np.ndarray, centre: np.ndarray, d: float
) -> np.ndarray:
    """Points ``(G, 2)`` where segments from a kept raw point to a removed one cross distance
    ``d`` [m] from the centre line: found by bisection (40 halvings, compiled)."""
    a = np.ascontiguousarray(inside_from, dtype=np.float64).reshape(-1, 2)
    b = np.ascontiguousarray(outside_to, dtype=np.float64).reshape(-1, 2)
    out = np.empty_like(a)
    _bisect_level(a, b, _segment_rows(np.asarray(centre, dtype=np.float64).reshape(-1, 4)),
                  float(d), out)  # fmt: skip
    return out


@kernel
def _bisect_level(a, b, k, d, out):  # pragma: no cover - compiled
    """``out[g]``: the point of ``a[g]``-``b[g]`` at distance ``d`` from the segments ``k``
    (rows as in :func:`_distance_to_segments`), ``a[g]`` being at least ``d`` away."""
    for g in range(a.shape[0]):
        sx = b[g, 0] - a[g, 0]
        sy = b[g, 1] - a[g, 1]
        lo = 0.0
        hi = 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if _distance_to_segments(a[g, 0] + mid * sx, a[g, 1] + mid * sy, k) >= d:
                lo = mid
            else:
                hi = mid
        out[g, 0] = a[g, 0] + lo * sx
        out[g, 1] = a[g, 1] + lo * sy


def offset_rings(pts: np.ndarray, closed: bool, d: float, tol: float) -> list[np.ndarray]:
    """Rings bounding ``{p : dist(p, centre line) < d}``.

    Each raw offset (see :func:`_raw_offset`) is cut where it comes closer than ``d`` to the
    centre line; a kept run ends where its raw curve crosses distance ``d - 0.3 tol``
    (bisection), which is the corner where another run (of the same or the other side) takes
    over, to within the tolerance. Runs
    are chained end to nearest start into rings, then simplified.
    """
    loops = [pts, pts[::-1]] if closed else [np.vstack((pts, pts[-2:0:-1]))]
    arc_step = min(math.pi / 8, 2.0 * math.acos(max(-1.0, 1.0 - 0.25 * tol / d)))
    centre = segments_of(pts, closed)
    runs: list[np.ndarray] = []
    full: list[bool] = []
    after, before = [], []  # removed raw points next to each run's end and start
    for q in loops:
        raw = _raw_offset(q, d, arc_step)
        keep = point_segment_distance(raw, centre) >= d * (1.0 - 1e-7)
        if keep.all():
            runs.append(raw)  # a whole ring
            full.append(True)
            after.append(raw[0])
            before.append(raw[-1])
            continue
        k = raw.shape[0]
        order = (np.arange(k) + int(np.flatnonzero(~keep)[0])) % k  # start on a removed point
        flags = np.concatenate(([0], keep[order].astype(np.int8), [0]))
        edges = np.diff(flags)
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True):
            idx = order[a : b + 1]
            runs.append(raw[idx])
            full.append(False)
            after.append(raw[(idx[-1] + 1) % k])
            before.append(raw[(idx[0] - 1) % k])
    if not runs:
        return []
    ends = np.array([r[-1] for r in runs])
    starts = np.array([r[0] for r in runs])
    cut = ~np.array(full)
    if cut.any():  # extend every cut run to where it crosses distance d
        level = d - 0.3 * tol  # below the raw chords' own sagitta (tol / 4)
        ends[cut] = _level_crossing(ends[cut], np.array(after)[cut], centre, level)
        starts[cut] = _level_crossing(starts[cut], np.array(before)[cut], centre, level)
    gap = np.hypot(*(ends[:, None, :] - starts[None, :, :]).transpose(2, 0, 1))
    nxt = -np.ones(len(runs), dtype=np.int64)
    taken = np.zeros(len(runs), dtype=bool)
    for flat in np.argsort(gap, axis=None):
        i, j = divmod(int(flat), len(runs))
        if nxt[i] < 0 and not taken[j]:
            nxt[i], taken[j] = j, True
    rings = []
    seen = np.zeros(len(runs), dtype=bool)
    for i0 in range(len(runs)):
        parts, i = [], i0
        while not seen[i]:
            seen[i] = True
            if cut[i]:
                parts.extend((starts[i : i + 1], runs[i], ends[i : i + 1]))
            else:
                parts.append(runs[i])
            i = int(nxt[i])
        if not parts:
            continue
        ring = simplify_ring(np.vstack(parts), 0.75 * tol)  # + arc sagitta tol / 4
        if ring.shape[0] >= 3 and abs(ring_area(ring)) > tol * tol:
            rings.append(ring)
    return rings

"""Maps: wall segments, landmarks (beacons), bounds, the navigable region; generators from a path.

A :class:`Map` holds

- ``walls`` ``(W, 4)`` float64 ``[x1, y1, x2, y2]`` [m]: the segments the robot collides with and
  the scanner sees (pymunk static segments in the world);
- ``landmarks`` ``(L, 2)`` [m]: beacon positions (points, not obstacles);
- ``bounds`` ``(xmin, ymin, xmax, ymax)`` [m]: the box everything lives in;
- ``region``: closed polygons (rings, each ``(K, 2)`` [m], first vertex not repeated) under the
  even-odd rule: the navigable region is the set of points inside an odd number of rings (the
  inside of a corridor, a floor plan minus its furniture). No rings: the whole bounds.

**Free space** (:meth:`Map.is_free`): a point is free iff it lies strictly inside ``bounds``,
inside the navigable region, and strictly farther than ``clearance`` [m] from every wall.

Generators build a map around a path (anything with ``sample(ds) -> (s, points (M, 2))``,
``closed`` and ``corridor``, such as :class:`mobrob_gym.paths.Path`, or a centre line ``(M, 2)``
array with ``closed=``): :func:`corridor_map`, :func:`rooms_map`, :func:`open_map`,
:func:`symmetric_map`, and the dispatcher :func:`make_map`. Every one places ``n_landmarks``
beacons along or near the path. Load and save: :mod:`mobrob_gym.world.map_io`.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobrob_gym.config import check_in_range, check_nonneg, check_positive, closest_key_hint

__all__ = [
    "MAP_KINDS",
    "Map",
    "centre_line",
    "corridor_map",
    "make_map",
    "open_map",
    "point_segment_distance",
    "rooms_map",
    "symmetric_map",
]

_CHUNK = 1_000_000  # pair entries per vectorised block [-]


# --------------------------------------------------------------------------------------------
# geometry


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance ``(M,)`` [m] from each point ``(M, 2)`` to the nearest segment ``(S, 4)``.

    ``inf`` where there are no segments. Vectorised, chunked over points.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    out = np.full(p.shape[0], np.inf)
    if s.shape[0] == 0 or p.shape[0] == 0:
        return out
    ax, ay = s[:, 0], s[:, 1]
    ex, ey = s[:, 2] - ax, s[:, 3] - ay
    ee = ex * ex + ey * ey
    inv_ee = np.divide(1.0, ee, out=np.zeros_like(ee), where=ee > 0)
    step = max(1, _CHUNK // s.shape[0])
    for i in range(0, p.shape[0], step):
        wx = p[i : i + step, :1] - ax
        wy = p[i : i + step, 1:] - ay
        t = np.clip((wx * ex + wy * ey) * inv_ee, 0.0, 1.0)
        dx, dy = wx - t * ex, wy - t * ey
        out[i : i + step] = np.sqrt((dx * dx + dy * dy).min(axis=1))
    return out


def _ring_edges(rings: Sequence[np.ndarray]) -> np.ndarray:
    """All edges ``(E, 4)`` of closed rings (last vertex joined to the first)."""
    if not rings:
        return np.zeros((0, 4))
    return np.concatenate([np.hstack((r, np.roll(r, -1, axis=0))) for r in rings])


def _inside_even_odd(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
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
    n = points.shape[0]
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        chord = points[j] - points[i]
        sub = points[i + 1 : j] - points[i]
        length = math.hypot(chord[0], chord[1])
        if length > 0.0:
            dist = np.abs(chord[0] * sub[:, 1] - chord[1] * sub[:, 0]) / length
        else:
            dist = np.hypot(sub[:, 0], sub[:, 1])
        k = int(np.argmax(dist))
        if dist[k] > tol:
            m = i + 1 + k
            keep[m] = True
            stack.extend(((i, m), (m, j)))
    return np.flatnonzero(keep)


def _simplify_ring(ring: np.ndarray, tol: float) -> np.ndarray:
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


def _ring_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _square(cx: float, cy: float, half: float) -> np.ndarray:
    """Counter-clockwise axis-aligned square ring ``(4, 2)`` [m]."""
    return np.array(
        (
            (cx - half, cy - half),
            (cx + half, cy - half),
            (cx + half, cy + half),
            (cx - half, cy + half),
        )
    )


def _rect(xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
    return np.array(((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)))


# --------------------------------------------------------------------------------------------
# the map


def _as_array(name: str, value: Any, cols: int, unit: str = "m") -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be an (N, {cols}) array of numbers [{unit}]: {exc}"
        ) from None
    if arr.size == 0:
        arr = arr.reshape(0, cols)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ValueError(f"{name} must be an (N, {cols}) array [{unit}], got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] must be finite [{unit}], got {arr[i].tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Map:
    """Walls, landmarks, bounds and navigable region of one world (see the module docstring).

    Validated on construction: non-finite or zero-length walls, non-finite landmarks or ring
    vertices, rings with fewer than 3 vertices and inverted bounds raise ``ValueError`` naming
    the field and index. Arrays are stored read-only.
    """

    walls: np.ndarray  # (W, 4) [x1, y1, x2, y2] [m]
    landmarks: np.ndarray  # (L, 2) beacon positions [m]
    bounds: tuple[float, float, float, float]  # (xmin, ymin, xmax, ymax) [m]
    name: str = "map"
    region: tuple[np.ndarray, ...] = field(default=())  # even-odd rings, each (K, 2) [m]

    def __post_init__(self) -> None:
        walls = _as_array("walls", self.walls, 4)
        length = np.hypot(walls[:, 2] - walls[:, 0], walls[:, 3] - walls[:, 1])
        short = np.flatnonzero(length <= 1e-9)
        if short.size:
            i = int(short[0])
            raise ValueError(
                f"walls[{i}] has zero length: {walls[i].tolist()} [m] (drop it or move an end)"
            )
        landmarks = _as_array("landmarks", self.landmarks, 2)
        b = self.bounds
        if isinstance(b, str | bytes) or not hasattr(b, "__len__") or len(b) != 4:
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) [m], got {b!r}")
        names = ("xmin", "ymin", "xmax", "ymax")
        bounds = tuple(
            check_in_range(f"bounds.{n}", v, -1e12, 1e12, "m")
            for n, v in zip(names, b, strict=True)
        )
        if not (bounds[0] < bounds[2] and bounds[1] < bounds[3]):
            raise ValueError(
                f"bounds must have xmin < xmax and ymin < ymax [m], got {list(bounds)} "
                "(are the corners swapped?)"
            )
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        if isinstance(self.region, np.ndarray) and self.region.ndim == 2:
            raise ValueError("region must be a sequence of rings (K, 2), not one array")
        rings = []
        for i, ring in enumerate(self.region):
            r = _as_array(f"region[{i}]", ring, 2)
            if r.shape[0] < 3:
                raise ValueError(f"region[{i}] must have at least 3 vertices, got {r.shape[0]}")
            rings.append(r)
        object.__setattr__(self, "walls", walls)
        object.__setattr__(self, "landmarks", landmarks)
        object.__setattr__(self, "bounds", bounds)
        object.__setattr__(self, "region", tuple(rings))
        object.__setattr__(self, "_region_edges", _ring_edges(rings))

    def __repr__(self) -> str:
        return (
            f"Map(name={self.name!r}, walls={self.walls.shape[0]}, "
            f"landmarks={self.landmarks.shape[0]}, bounds={self.bounds}, "
            f"region={len(self.region)} rings)"
        )

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        """Distance ``(M,)`` [m] from each point ``(M, 2)`` to the nearest wall (inf: none)."""
        return point_segment_distance(points, self.walls)

    def in_region(self, points: np.ndarray) -> np.ndarray:
        """``(M,)`` bool: inside the navigable region (even-odd over ``region``; no rings: all)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if not self.region:
            return np.ones(p.shape[0], dtype=bool)
        return _inside_even_odd(p, self._region_edges)

    def is_free(self, points: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        """``(M,)`` bool: strictly inside bounds, in the region, > ``clearance`` [m] from walls."""
        check_nonneg("clearance", clearance, "m")
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        xmin, ymin, xmax, ymax = self.bounds
        ok = (p[:, 0] > xmin) & (p[:, 0] < xmax) & (p[:, 1] > ymin) & (p[:, 1] < ymax)
        ok &= np.isfinite(p).all(axis=1)
        idx = np.flatnonzero(ok)
        if idx.size:
            sub = self.in_region(p[idx])
            idx = idx[sub]
            ok[:] = False
            ok[idx[self.distance_to_walls(p[idx]) > clearance]] = True
        return ok

    def free_space_sample(
        self, rng: np.random.Generator, n: int, clearance: float = 0.0
    ) -> np.ndarray:
        """``n`` points ``(n, 2)`` [m] uniform over free space (rejection sampling in bounds).

        Raises ``ValueError`` if no free point turns up (no free space at this clearance) or
        the free fraction is too small to fill ``n`` within the draw budget.
        """
        n = int(n)
        if n < 0:
            raise ValueError(f"n must be >= 0, got {n}")
        xmin, ymin, xmax, ymax = self.bounds
        got: list[np.ndarray] = []
        have, drawn = 0, 0
        budget = 200 * max(n, 1) + 20_000
        while have < n:
            batch = max(256, 4 * (n - have))
            pts = np.column_stack((rng.uniform(xmin, xmax, batch), rng.uniform(ymin, ymax, batch)))
            good = pts[self.is_free(pts, clearance)]
            got.append(good)
            have += good.shape[0]
            drawn += batch
            if have < n and drawn >= budget:
                if have == 0:
                    raise ValueError(
                        f"map {self.name!r} has no free space with clearance {clearance} [m] "
                        f"(0 of {drawn} samples in bounds {self.bounds} were free); "
                        "lower the clearance or check the walls and region"
                    )
                raise ValueError(
                    f"map {self.name!r}: only {have} of {drawn} samples free with clearance "
                    f"{clearance} [m]; too little free space to draw {n} points"
                )
        return np.concatenate(got)[:n] if got else np.zeros((0, 2))

    def rotated(self, angle: float, about: tuple[float, float] = (0.0, 0.0)) -> Map:
        """This map rotated by ``angle`` [rad] about the point ``about`` [m]."""
        c, s = math.cos(angle), math.sin(angle)
        cx, cy = float(about[0]), float(about[1])

        def rot(p: np.ndarray) -> np.ndarray:
            x, y = p[..., 0] - cx, p[..., 1] - cy
            return np.stack((cx + c * x - s * y, cy + s * x + c * y), axis=-1)

        walls = rot(self.walls.reshape(-1, 2, 2)).reshape(-1, 4)
        corners = rot(
            np.array(
                (
                    (self.bounds[0], self.bounds[1]),
                    (self.bounds[2], self.bounds[3]),
                    (self.bounds[0], self.bounds[3]),
                    (self.bounds[2], self.bounds[1]),
                )
            )
        )
        bounds = (*corners.min(axis=0), *corners.max(axis=0))
        return Map(
            walls, rot(self.landmarks), bounds, self.name, tuple(rot(r) for r in self.region)
        )


# --------------------------------------------------------------------------------------------
# the centre line a generator works from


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


def _segments_of(pts: np.ndarray, closed: bool) -> np.ndarray:
    ends = np.vstack((pts, pts[:1])) if closed else pts
    return np.hstack((ends[:-1], ends[1:]))


def _walls_of_rings(rings: Sequence[np.ndarray]) -> np.ndarray:
    return _ring_edges(list(rings))


def _bounds_around(points: np.ndarray, margin: float) -> tuple[float, float, float, float]:
    lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


# --------------------------------------------------------------------------------------------
# corridor: the boundary of the set of points within d of the centre line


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
    ``d`` [m] from the centre line: found by bisection, all gaps at once."""
    lo = np.zeros(inside_from.shape[0])
    hi = np.ones(inside_from.shape[0])
    step = outside_to - inside_from
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        far = point_segment_distance(inside_from + mid[:, None] * step, centre) >= d
        lo = np.where(far, mid, lo)
        hi = np.where(far, hi, mid)
    return inside_from + lo[:, None] * step


def _offset_rings(pts: np.ndarray, closed: bool, d: float, tol: float) -> list[np.ndarray]:
    """Rings bounding ``{p : dist(p, centre line) < d}``.

    Each raw offset (see :func:`_raw_offset`) is cut where it comes closer than ``d`` to the
    centre line; a kept run ends where its raw curve crosses distance ``d - 0.3 tol``
    (bisection), which is the corner where another run (of the same or the other side) takes
    over, to within the tolerance. Runs
    are chained end to nearest start into rings, then simplified.
    """
    loops = [pts, pts[::-1]] if closed else [np.vstack((pts, pts[-2:0:-1]))]
    arc_step = min(math.pi / 8, 2.0 * math.acos(max(-1.0, 1.0 - 0.25 * tol / d)))
    centre = _segments_of(pts, closed)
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
        ring = _simplify_ring(np.vstack(parts), 0.75 * tol)  # + arc sagitta tol / 4
        if ring.shape[0] >= 3 and abs(_ring_area(ring)) > tol * tol:
            rings.append(ring)
    return rings


def corridor_map(
    path: Any,
    wall_distance: float = 1.0,
    rng: np.random.Generator | None = None,
    *,
    n_landmarks: int = 8,
    ds: float | None = None,
    tol: float = 0.01,
    margin: float = 1.0,
    closed: bool | None = None,
    name: str = "corridor",
) -> Map:
    """Walls along both sides of the path at ``wall_distance`` [m]: a corridor.

    The walls are the boundary of the set of points closer than ``wall_distance`` to the
    (densely sampled, every ``ds`` [m]) centre line: offset polylines with round joins on the
    outside of corners, clipped where the inside of a tight curve or a crossing comes closer
    than ``wall_distance`` to another part of the path (so they never self-intersect or cross
    the centre line), then simplified within ``tol`` [m]. A closed path gives closed loops (two,
    or more where the path crosses itself); an open one a single loop with half-circle end
    caps. Every wall point is within ``tol`` of ``wall_distance`` from the centre line (chords
    cut the outside of curves and bulge past the inside by at most ``tol``). The navigable
    region is the inside of that boundary. Landmarks: alternate sides, 30-90 % of the way to
    the wall (evenly spaced along the path if ``rng`` is None).
    """
    d = check_positive("wall_distance", wall_distance, "m")
    check_positive("tol", tol, "m")
    if tol >= d / 4:
        raise ValueError(f"tol must be < wall_distance / 4 [m], got {tol} (wall_distance {d})")
    ds = min(0.05, d / 5) if ds is None else check_positive("ds", ds, "m")
    pts, closed, _ = centre_line(path, ds, closed)
    rings = _offset_rings(pts, closed, d, tol)
    walls = _walls_of_rings(rings)
    bounds = _bounds_around(np.vstack([*rings, pts]), check_nonneg("margin", margin, "m"))
    landmarks = _landmarks_near(pts, closed, rng, n_landmarks, 0.3 * d, 0.9 * d)
    return Map(walls, landmarks, bounds, name, tuple(rings))


# --------------------------------------------------------------------------------------------
# landmarks and obstacles


def _landmarks_near(
    pts: np.ndarray,
    closed: bool,
    rng: np.random.Generator | None,
    n: int,
    lo: float,
    hi: float,
) -> np.ndarray:
    """``n`` points beside the centre line, lateral offset in ``[lo, hi]`` [m], sides alternating.

    With an rng: uniform positions along the line and offsets; without: evenly spaced, offset
    ``(lo + hi) / 2``.
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"n_landmarks must be >= 0, got {n}")
    if n == 0:
        return np.zeros((0, 2))
    ends = np.vstack((pts, pts[:1])) if closed else pts
    seg = np.diff(ends, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    if rng is None:
        s = (np.arange(n) + 0.5) / n * cum[-1]
        off = np.full(n, (lo + hi) / 2)
    else:
        s = np.sort(rng.uniform(0.0, cum[-1], n))
        off = rng.uniform(lo, hi, n)
    side = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, seg.shape[0] - 1)
    t = seg[k] / seg_len[k, None]
    base = ends[k] + t * (s - cum[k])[:, None]
    normal = np.column_stack((-t[:, 1], t[:, 0]))
    return base + (side * off)[:, None] * normal


def _box_distance(centres: np.ndarray, halves: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance ``(K,)`` [m] from axis-aligned squares (centre, half side) to a point cloud."""
    if points.shape[0] == 0:
        return np.full(centres.shape[0], np.inf)
    dx = np.maximum(np.abs(points[None, :, 0] - centres[:, :1]) - halves[:, None], 0.0)
    dy = np.maximum(np.abs(points[None, :, 1] - centres[:, 1:]) - halves[:, None], 0.0)
    return np.sqrt((dx * dx + dy * dy).min(axis=1))


def _place_squares(
    rng: np.random.Generator,
    n: int,
    half: float | tuple[float, float],
    box: tuple[float, float, float, float],
    keep_clear: Callable[[np.ndarray, np.ndarray], np.ndarray],
    gap: float,
    tries: int = 64,
) -> list[np.ndarray]:
    """Up to ``n`` axis-aligned squares (rings) with centres in ``box``, by rejection.

    ``half`` is the half side [m] or a (lo, hi) range to draw it from; ``keep_clear(centres
    (K, 2), halves (K,)) -> bool (K,)`` says which candidates are acceptable; squares stay more
    than ``gap`` [m] apart. Fewer than ``n`` if the box runs out of room within ``tries``.
    """
    placed = np.zeros((0, 3))
    if n <= 0 or box[0] >= box[2] or box[1] >= box[3]:
        return []
    for _ in range(tries):
        if placed.shape[0] >= n:
            break
        k = 4 * (n - placed.shape[0])
        c = np.column_stack((rng.uniform(box[0], box[2], k), rng.uniform(box[1], box[3], k)))
        h = np.full(k, float(half)) if np.isscalar(half) else rng.uniform(half[0], half[1], k)
        for i in np.flatnonzero(keep_clear(c, h)):
            gaps = np.abs(placed[:, :2] - c[i]).max(axis=1) - placed[:, 2] - h[i]
            if placed.shape[0] < n and np.all(gaps > gap):
                placed = np.vstack((placed, (c[i, 0], c[i, 1], h[i])))
    return [_square(cx, cy, hh) for cx, cy, hh in placed]


def _require_rng(rng: Any, who: str) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise ValueError(
            f"{who} draws its layout at random: pass rng=np.random.default_rng(seed), got {rng!r}"
        )
    return rng


# --------------------------------------------------------------------------------------------
# rooms, open, symmetric


def _wall_runs(
    line: np.ndarray, path_segs: np.ndarray, clear: float, h: float, min_len: float = 0.3
) -> list[np.ndarray]:
    """Pieces ``[x1, y1, x2, y2]`` of ``line`` farther than ``clear`` [m] from the path
    (pieces shorter than about ``min_len`` [m] are dropped)."""
    a, b = line[:2], line[2:]
    n = max(2, math.ceil(math.hypot(*(b - a)) / h) + 1)
    pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    ok = point_segment_distance(pts, path_segs) > clear
    flags = np.diff(np.concatenate(([0], ok.astype(np.int8), [0])))
    return [
        np.concatenate((pts[i], pts[j - 1]))
        for i, j in zip(np.flatnonzero(flags == 1), np.flatnonzero(flags == -1), strict=True)
        if (j - 1 - i) * h >= min_len
    ]


def _cuts(lo: float, hi: float, size: tuple[float, float], rng: np.random.Generator) -> list[float]:
    """Room wall positions strictly between ``lo`` and ``hi``, gaps drawn from ``size``."""
    cuts, x = [], lo
    while True:
        x += rng.uniform(size[0], size[1])
        if x > hi - 0.5 * size[0]:
            return cuts
        cuts.append(float(x))


def rooms_map(
    path: Any,
    rng: np.random.Generator | None = None,
    *,
    wall_distance: float = 1.0,
    room_size: tuple[float, float] = (3.0, 5.0),
    merge_prob: float = 0.2,
    n_clutter: int = 6,
    clutter_size: tuple[float, float] = (0.3, 0.7),
    margin: float = 1.0,
    n_landmarks: int = 8,
    ds: float = 0.05,
    closed: bool | None = None,
    name: str = "rooms",
) -> Map:
    """An indoor floor plan the path runs through.

    The plan is the path's bounding box grown by ``wall_distance + margin`` [m], cut into a
    grid of rectangular rooms with sides drawn from ``room_size`` [m]; each wall between two
    rooms is left out with probability ``merge_prob`` (open-plan rooms). Wherever the path comes
    within ``wall_distance`` of a room wall a doorway is cut (the wall is removed over the
    stretch closer than ``wall_distance`` plus 2 cm), so the path's centre line stays more than
    ``wall_distance`` from every wall. Up to ``n_clutter`` square boxes (furniture, side from
    ``clutter_size`` [m]) stand in the rooms, also more than ``wall_distance`` from the path and
    at least 0.3 m from other walls. The navigable region is the plan minus the boxes.
    """
    rng = _require_rng(rng, "rooms_map")
    c = check_positive("wall_distance", wall_distance, "m")
    check_in_range("merge_prob", merge_prob, 0.0, 1.0)
    if not 0 < room_size[0] <= room_size[1]:
        raise ValueError(f"room_size must be (lo, hi) with 0 < lo <= hi [m], got {room_size}")
    if not 0 < clutter_size[0] <= clutter_size[1]:
        raise ValueError(f"clutter_size must be (lo, hi), 0 < lo <= hi [m], got {clutter_size}")
    pts, closed, _ = centre_line(path, ds, closed)
    path_segs = _segments_of(pts, closed)
    xmin, ymin, xmax, ymax = _bounds_around(pts, c + check_nonneg("margin", margin, "m"))
    xs, ys = _cuts(xmin, xmax, room_size, rng), _cuts(ymin, ymax, room_size, rng)
    gx, gy = [xmin, *xs, xmax], [ymin, *ys, ymax]
    pieces = [np.array((x, gy[j], x, gy[j + 1])) for x in xs for j in range(len(gy) - 1)]
    pieces += [np.array((gx[i], y, gx[i + 1], y)) for y in ys for i in range(len(gx) - 1)]
    pieces = [p for p, u in zip(pieces, rng.random(len(pieces)), strict=True) if u >= merge_prob]
    h = min(0.02, c / 10)
    walls = [w for p in pieces for w in _wall_runs(p, path_segs, c + 0.02, h)]
    walls += list(_ring_edges([_rect(xmin, ymin, xmax, ymax)]))
    walls_arr = np.array(walls)
    wall_pts = _sample_segments(walls_arr)
    lo, hi = clutter_size[0] / 2, clutter_size[1] / 2

    def clear(centres: np.ndarray, halves: np.ndarray) -> np.ndarray:
        return (_box_distance(centres, halves, pts) > c + ds) & (
            _box_distance(centres, halves, wall_pts) > 0.3
        )

    box = (xmin + lo, ymin + lo, xmax - lo, ymax - lo)
    boxes = _place_squares(rng, int(n_clutter), (lo, hi), box, clear, gap=0.3)
    rings = (_rect(xmin, ymin, xmax, ymax), *boxes)
    walls_arr = np.vstack((walls_arr, _ring_edges(boxes))) if boxes else walls_arr
    landmarks = _landmarks_near(pts, closed, rng, n_landmarks, 0.3 * c, 0.9 * c)
    return Map(walls_arr, landmarks, (xmin, ymin, xmax, ymax), name, rings)


def open_map(
    path: Any,
    rng: np.random.Generator | None = None,
    *,
    wall_distance: float = 1.0,
    margin: float = 2.0,
    n_pillars: int = 8,
    pillar_size: float = 0.3,
    n_landmarks: int = 8,
    ds: float = 0.05,
    closed: bool | None = None,
    name: str = "open",
) -> Map:
    """Open ground: four boundary walls ``wall_distance + margin`` [m] around the path's box,
    up to ``n_pillars`` square pillars (side ``pillar_size`` [m], small square wall loops) more
    than ``wall_distance`` from the path, and beacons away from the path (lateral offset
    between ``wall_distance`` and ``wall_distance + margin / 2``). Region: bounds minus pillars.
    """
    rng = _require_rng(rng, "open_map")
    c = check_positive("wall_distance", wall_distance, "m")
    half = check_positive("pillar_size", pillar_size, "m") / 2
    pts, closed, _ = centre_line(path, ds, closed)
    bounds = _bounds_around(pts, c + check_nonneg("margin", margin, "m"))
    xmin, ymin, xmax, ymax = bounds

    def clear(centres: np.ndarray, halves: np.ndarray) -> np.ndarray:
        return _box_distance(centres, halves, pts) > c + ds

    box = (xmin + half + 0.3, ymin + half + 0.3, xmax - half - 0.3, ymax - half - 0.3)
    pillars = _place_squares(rng, int(n_pillars), half, box, clear, gap=0.5)
    walls = (
        np.vstack((_ring_edges([_rect(*bounds)]), _ring_edges(pillars)))
        if pillars
        else _ring_edges([_rect(*bounds)])
    )
    region = (_rect(*bounds), *pillars)
    plain = Map(walls, np.zeros((0, 2)), bounds, name, region)
    n_lm = int(n_landmarks)
    lm = _landmarks_near(pts, closed, rng, 4 * n_lm, c, c + margin / 2)  # candidates
    lm = lm[plain.is_free(lm, 0.05)][:n_lm]
    return Map(walls, lm, bounds, name, region)


def symmetric_map(
    path: Any = None,
    rng: np.random.Generator | None = None,
    *,
    wall_distance: float = 1.0,
    size: tuple[float, float] | None = None,
    margin: float = 1.0,
    n_pillars: int = 2,
    pillar_size: float = 0.4,
    n_stubs: int = 2,
    stub_length: float = 0.8,
    n_landmarks: int = 4,
    ds: float = 0.05,
    closed: bool | None = None,
    name: str = "symmetric",
) -> Map:
    """A rectangular room that equals its own 180 deg rotation (global localisation is ambiguous).

    The room is centred on the path's bounding box (on the origin without a path), its size
    ``size`` [m] or the box grown by ``wall_distance + margin`` [m]. Pillars (squares of side
    ``pillar_size`` [m]), wall stubs (``stub_length`` [m] long, from the long walls inwards)
    and landmarks come in pairs ``p`` and ``2 c - p`` about the centre ``c``; counts are
    rounded up to even. Pillars and stubs stay more than ``wall_distance`` from the path.
    """
    rng = _require_rng(rng, "symmetric_map")
    cdist = check_positive("wall_distance", wall_distance, "m")
    half_p = check_positive("pillar_size", pillar_size, "m") / 2
    check_positive("stub_length", stub_length, "m")
    pts: np.ndarray | None = None
    if path is not None:
        pts, closed, _ = centre_line(path, ds, closed)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = (lo + hi) / 2
        half = (hi - lo) / 2 + cdist + check_nonneg("margin", margin, "m")
    else:
        centre, half = np.zeros(2), np.array((4.0, 3.0))
    if size is not None:
        half = np.array([check_positive(f"size[{i}]", v, "m") for i, v in enumerate(size)]) / 2
    cx, cy = float(centre[0]), float(centre[1])
    bounds = (cx - half[0], cy - half[1], cx + half[0], cy + half[1])

    def flip(p: np.ndarray) -> np.ndarray:
        return 2.0 * centre - p

    both = np.zeros((0, 2)) if pts is None else np.vstack((pts, flip(pts)))  # path and mirror

    def clear(centres: np.ndarray, halves: np.ndarray) -> np.ndarray:
        return _box_distance(centres, halves, both) > cdist + ds

    # first pillars left of the centre line x = cx, so a pillar never meets a mirror image
    box = (
        bounds[0] + half_p + 0.5,
        bounds[1] + half_p + 0.5,
        cx - half_p - 0.3,
        bounds[3] - half_p - 0.5,
    )
    firsts = _place_squares(rng, (int(n_pillars) + 1) // 2, half_p, box, clear, gap=0.5)
    pillars = [r for ring in firsts for r in (ring, flip(ring))]
    n_stub_pairs = (int(n_stubs) + 1) // 2
    stubs: list[np.ndarray] = []
    for u in rng.uniform(-0.8, 0.8, 8 * n_stub_pairs):
        if len(stubs) >= 2 * n_stub_pairs:
            break
        if half[0] >= half[1]:  # from the bottom wall up (its mirror: from the top wall down)
            x = cx + u * half[0]
            stub = np.array((x, bounds[1], x, bounds[1] + stub_length))
        else:  # from the left wall inwards
            y = cy + u * half[1]
            stub = np.array((bounds[0], y, bounds[0] + stub_length, y))
        pair = np.vstack((stub, flip(stub.reshape(2, 2)).reshape(4)))
        along = _sample_segments(pair)
        if both.shape[0] and point_segment_distance(both, pair).min() <= cdist:
            continue
        if pillars and point_segment_distance(along, _ring_edges(pillars)).min() < 0.3:
            continue
        if stubs and point_segment_distance(along, np.array(stubs)).min() < 0.3:
            continue
        stubs.extend(pair)
    walls = [_ring_edges([_rect(*bounds)])]
    if pillars:
        walls.append(_ring_edges(pillars))
    if stubs:
        walls.append(np.array(stubs))
    n_pairs = (int(n_landmarks) + 1) // 2
    if pts is not None:
        lm = _landmarks_near(pts, closed, rng, n_pairs, 0.3 * cdist, 0.9 * cdist)
    else:
        lm = np.column_stack(
            (rng.uniform(bounds[0], bounds[2], n_pairs), rng.uniform(bounds[1], bounds[3], n_pairs))
        )
    lm = np.vstack((lm, flip(lm))) if n_pairs else np.zeros((0, 2))
    out = Map(np.vstack(walls), lm, bounds, name, (_rect(*bounds), *pillars))
    if pts is not None and not out.is_free(pts, cdist).all():
        raise ValueError(
            f"the path leaves the symmetric room of size {tuple(2 * half)} [m] or comes within "
            f"wall_distance {cdist} [m] of its walls: enlarge size or leave it None"
        )
    return out


def _sample_segments(segs: np.ndarray, h: float = 0.02) -> np.ndarray:
    """Points along segments ``(S, 4)`` [m], ends included, at most ``h`` [m] apart."""
    segs = np.asarray(segs, dtype=np.float64).reshape(-1, 4)
    n = np.ceil(np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]) / h).astype(np.int64)
    n = np.maximum(n, 1) + 1
    k = np.repeat(np.arange(segs.shape[0]), n)
    frac = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / (n[k] - 1)
    return segs[k, :2] + frac[:, None] * (segs[k, 2:] - segs[k, :2])


# --------------------------------------------------------------------------------------------
# dispatcher

MAP_KINDS: dict[str, Callable[..., Map]] = {
    "corridor": corridor_map,
    "rooms": rooms_map,
    "open": open_map,
    "symmetric": symmetric_map,
}


def make_map(kind: str, path: Any, rng: np.random.Generator | None = None, **params: Any) -> Map:
    """Build a map of ``kind`` (``corridor``, ``rooms``, ``open``, ``symmetric``) around ``path``.

    ``params`` go to the generator as keywords (e.g. ``wall_distance``, ``n_landmarks``); an
    unknown kind or keyword raises ``ValueError`` naming it and the closest valid one.
    """
    if kind not in MAP_KINDS:
        raise ValueError(f"unknown map kind {kind!r}" + closest_key_hint(str(kind), MAP_KINDS))
    gen = MAP_KINDS[kind]
    valid = [p for p in inspect.signature(gen).parameters if p not in ("path", "rng")]
    for key in params:
        if key not in valid:
            raise ValueError(
                f"unknown parameter {key!r} for a {kind!r} map" + closest_key_hint(key, valid)
            )
    return gen(path, rng=rng, **params)

"""``Path``: a chain of line, arc and spline segments parameterised by arc length ``s`` [m].

Conventions (see docs/ARCHITECTURE.md):

- ``s`` runs from 0 at the start to ``length``. On a closed path every ``s`` is taken modulo
  ``length`` (results in ``[0, length)``); on an open path it is clipped to ``[0, length]``.
- At a join, ``s`` belongs to the later segment: ``heading_at`` a sharp corner is the
  outgoing heading, ``curvature_at`` reports the segments' own curvature (0 at polyline
  corners; a corner is a turn of zero length, see ``vertices``).
- Headings in ``[-pi, pi)`` [rad], counter-clockwise from +x; curvature > 0 turning left
  [1/m].
- ``project(p)`` finds the nearest point of the path: ``s``, the signed offset [m] (its
  magnitude is the Euclidean distance to the path; > 0 when ``p`` lies on the LEFT of the
  direction of travel) and the heading at ``s``. At a sharp corner the side is judged
  against the bisector of the two tangents, so points outside a left turn are on the right.
  Beyond the ends of an open path the distance is to the end point.
- With ``s_hint`` only ``s`` within ``search_window`` [m] of the hint is searched (cost
  independent of the path length, and the right branch where the path passes close to
  itself, e.g. the figure-eight crossing). Without a hint the whole path is searched.
"""

from __future__ import annotations

import copy
import itertools
import math
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from numbers import Real
from typing import Any

import numpy as np

from mobrob_gym.config import check_nonneg, check_positive
from mobrob_gym.paths.path_kernels import (
    PointTables,
    ProjectionTables,
    points_on_lines_and_arcs,
    project_one_on_lines_and_arcs,
)
from mobrob_gym.paths.segment_tables import SegmentTables, project_many
from mobrob_gym.paths.segments import ArcSegment, LineSegment
from mobrob_gym.paths.spline import SplineSegment

__all__ = ["Path", "Segment"]

_MAX_SAMPLINGS = 4  # samplings (one per ds) a path keeps for sample() [-]

Segment = LineSegment | ArcSegment | SplineSegment
TAU = 2.0 * math.pi
JOIN_TOL = 1e-6  # [m] largest gap allowed between consecutive segments
_REAL = (Real, np.integer, np.floating)


class Path:
    """A chain of segments with arc-length geometry, projection and sampling.

    Args:
        segments: ``LineSegment`` / ``ArcSegment`` / ``SplineSegment`` objects, each starting
            where the previous one ends (within 1 micrometre).
        closed: the last segment ends where the first starts; ``s`` wraps modulo ``length``.
        corridor: corridor half-width [m] (>= 0): the band a follower should stay in and
            where map generators put the walls.
        search_window: half-width [m] of the arc-length window searched around ``s_hint``.
        name: a label (named tracks set it).
        spec: the description the path was built from (``to_spec`` returns it).

    Attributes: ``length`` [m], ``closed``, ``corridor`` [m], ``segments``, ``segment_starts``
    (n + 1,) [m], ``vertices`` (V, 2) [m] (segment joins and spline waypoints, start
    included; the end too on open paths, not repeated on closed ones), ``vertex_s`` (V,) [m],
    ``bounds`` (xmin, ymin, xmax, ymax) [m] of the centre line, ``tables`` the segments as
    arrays (:class:`~mobrob_gym.paths.segment_tables.SegmentTables`), and for paths of lines
    and arcs only (else None) the compiled kernels' ``point_tables``
    (:class:`~mobrob_gym.paths.path_kernels.PointTables`) and ``projection_tables``
    (:class:`~mobrob_gym.paths.path_kernels.ProjectionTables`).
    """

    def __init__(
        self,
        segments: Sequence[Segment],
        *,
        closed: bool = False,
        corridor: float = 0.5,
        search_window: float = 2.0,
        name: str | None = None,
        spec: Mapping[str, Any] | None = None,
    ) -> None:
        segs = tuple(segments)
        if not segs:
            raise ValueError("Path needs at least one segment")
        for i, seg in enumerate(segs):
            if not isinstance(seg, LineSegment | ArcSegment | SplineSegment):
                raise ValueError(f"Path segment {i} must be a Line/Arc/SplineSegment, got {seg!r}")
        if not isinstance(closed, bool | np.bool_):
            raise ValueError(f"Path closed must be True or False, got {closed!r}")
        n = len(segs)
        pairs = [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if closed else [])
        for i, j in pairs:
            gap = math.dist(segs[i].end, segs[j].start)
            if gap > JOIN_TOL:
                what = "the first segment's start (closing the loop)" if j == 0 else f"segment {j}"
                raise ValueError(
                    f"Path segment {i} ends at {segs[i].end.tolist()} but {what} starts at "
                    f"{segs[j].start.tolist()} (gap {gap:.3g} m > {JOIN_TOL} m)"
                )
        self.segments = segs
        self.closed = bool(closed)
        self.corridor = check_nonneg("corridor", corridor, "m")
        self.search_window = check_positive("search_window", search_window, "m")
        self.name = name
        self._spec = None if spec is None else dict(spec)
        self._n = n
        self._samples: dict[float, tuple[np.ndarray, np.ndarray]] = {}  # see sample()
        t = self.tables = SegmentTables(segs, self.closed)
        s0 = np.concatenate([[0.0], np.cumsum(t.lengths)])
        self.length = float(s0[-1])
        self.segment_starts = s0
        # plain-float copies for the scalar hot paths (list indexing beats array indexing)
        self._start_s_list, self._lengths_list = s0.tolist(), t.lengths.tolist()
        self._start_heading_list = [s.start_heading for s in segs]
        self._build_vertices()
        for a in (self.segment_starts, t.lengths, self.vertices, self.vertex_s):
            a.flags.writeable = False
        self.point_tables: PointTables | None = None
        self.projection_tables: ProjectionTables | None = None
        if not t.splines:
            self.point_tables = t.point_tables(self.closed, self.length)
            self.projection_tables = t.projection_tables(segs, self.closed, s0)
        # what the kernels get: plain tuples (numba types a NamedTuple argument more slowly)
        self._point_args = None if self.point_tables is None else tuple(self.point_tables)
        self._projection_args = (
            None if self.projection_tables is None else tuple(self.projection_tables)
        )

    # ------------------------------------------------------------------ construction
    def _build_vertices(self) -> None:
        verts, vs = [], []
        for i, seg in enumerate(self.segments):
            verts.append(seg.start)
            vs.append(self._start_s_list[i])
            for b in seg.breaks:
                verts.append(seg.point_at(b))
                vs.append(self._start_s_list[i] + b)
        if not self.closed:
            verts.append(self.segments[-1].end)
            vs.append(self.length)
        self.vertices = np.array(verts, dtype=np.float64).reshape(-1, 2)
        self.vertex_s = np.array(vs, dtype=np.float64)
        self._vertex_sl = self.vertex_s.tolist()

    def __repr__(self) -> str:
        kinds = "".join(s.kind[0].upper() for s in self.segments)
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"Path({label}{self._n} segments [{kinds[:40]}], length={self.length:.3f} m, "
            f"closed={self.closed}, corridor={self.corridor})"
        )

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) [m] of the centre line."""
        b = np.array([s.bbox() for s in self.segments])
        return (
            float(b[:, 0].min()),
            float(b[:, 1].min()),
            float(b[:, 2].max()),
            float(b[:, 3].max()),
        )

    def to_spec(self) -> dict[str, Any]:
        """A plain-dict description (YAML/JSON ready) that ``path_from_spec`` rebuilds."""
        if self._spec is not None:
            return copy.deepcopy(self._spec)
        return {
            "segments": [s.to_spec() for s in self.segments],
            "closed": self.closed,
            "corridor": self.corridor,
        }

    # ------------------------------------------------------------------ arc length helpers
    def _normalise(self, s: np.ndarray) -> np.ndarray:
        if self.closed:
            return np.mod(s, self.length)
        return np.minimum(np.maximum(s, 0.0), self.length)

    def segment_index_at(self, s: Any) -> Any:
        """Index of the segment holding ``s`` (the later one at a join); int or int array."""
        arr = self._normalise(np.asarray(s, dtype=np.float64))
        idx = np.searchsorted(self.tables.joins, arr, side="right")
        return int(idx) if idx.ndim == 0 else idx

    def next_vertex_index(self, s: Any) -> Any:
        """Index into ``vertices`` of the first vertex strictly ahead of ``s``.

        Closed paths wrap (after the last vertex comes vertex 0, at ``s = length``); on open
        paths it stays at the end vertex ``V - 1`` once that is the only one left.
        """
        v = len(self.vertex_s)
        if isinstance(s, _REAL):  # one arc length: plain floats, the same answer
            x = float(s)
            x = x % self.length if self.closed else min(max(x, 0.0), self.length)
            i = bisect_right(self._vertex_sl, x)
            return (0 if i >= v else i) if self.closed else min(i, v - 1)
        arr = self._normalise(np.asarray(s, dtype=np.float64))
        i = np.searchsorted(self.vertex_s, arr, side="right")
        i = np.where(i >= v, 0, i) if self.closed else np.minimum(i, v - 1)
        return int(i) if i.ndim == 0 else i

    def _local(self, s: Any) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
        arr = np.asarray(s, dtype=np.float64)
        flat = self._normalise(arr.reshape(-1))
        idx = np.searchsorted(self.tables.joins, flat, side="right")
        return idx, flat - self.tables.start_s[idx], arr.shape

    # ------------------------------------------------------------------ evaluation
    def _frame_scalar(self, s: float) -> tuple[float, float, float, float]:
        """Point and unit tangent at one ``s`` [m], in plain floats."""
        length = self.length
        if self.closed:
            s %= length
        else:
            s = 0.0 if s < 0.0 else (length if s > length else s)
        i = bisect_right(self._start_s_list, s) - 1
        i = 0 if i < 0 else (self._n - 1 if i >= self._n else i)
        return self.segments[i].frame_scalar(s - self._start_s_list[i])

    def point_at(self, s: Any) -> np.ndarray:
        """Point(s) [m] at arc length ``s`` [m]: shape ``s.shape + (2,)``."""
        if isinstance(s, _REAL):
            x, y, _, _ = self._frame_scalar(float(s))
            return np.array([x, y])
        if (
            self._point_args is not None
            and type(s) is np.ndarray
            and s.ndim == 1
            and (s.dtype == np.float64)
        ):
            out = np.empty((s.shape[0], 2))  # lines and arcs only: one compiled pass
            points_on_lines_and_arcs(s, self._point_args, out)
            return out
        idx, u, shape = self._local(s)
        return self.tables.points(idx, u).reshape(*shape, 2)

    def heading_at(self, s: Any) -> Any:
        """Tangent heading(s) [rad] in [-pi, pi) at ``s`` [m]; float for a scalar ``s``."""
        if isinstance(s, _REAL):
            _, _, tx, ty = self._frame_scalar(float(s))
            h = math.atan2(ty, tx)
            return h - TAU if h >= math.pi else h
        idx, u, shape = self._local(s)
        h = self.tables.headings(idx, u).reshape(shape)
        return float(h) if h.ndim == 0 else h

    def curvature_at(self, s: Any) -> Any:
        """Signed curvature(s) [1/m] (> 0 turning left) at ``s`` [m]; float for a scalar."""
        idx, u, shape = self._local(s)
        k = self.tables.curvatures(idx, u).reshape(shape)
        return float(k) if k.ndim == 0 else k

    def pose_at(self, s: Any) -> np.ndarray:
        """``(x, y, heading)`` [m, m, rad] at ``s`` [m]: shape ``s.shape + (3,)``."""
        idx, u, shape = self._local(s)
        out = np.empty((len(u), 3))
        out[:, :2] = self.tables.points(idx, u)
        out[:, 2] = self.tables.headings(idx, u)
        return out.reshape(*shape, 3)

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Centre-line samples at most ``ds`` [m] apart: ``(s (M,), points (M, 2))``.

        Every segment (spline: every waypoint interval) is split evenly, so all ``vertices``
        (joins, sharp corners, spline waypoints) are samples. Both ends are
        included; on a closed path the last sample (``s = length``) repeats the first point.
        """
        ds = check_positive("ds", ds, "m")
        # The map and the realistic world each sample the centre line at a reset: the path
        # keeps its last _MAX_SAMPLINGS samplings (it does not change) and hands out copies.
        kept = self._samples.get(ds)
        if kept is None:
            kept = self._sample(ds)
            if len(self._samples) >= _MAX_SAMPLINGS:
                del self._samples[next(iter(self._samples))]
            self._samples[ds] = kept
        return kept[0].copy(), kept[1].copy()

    def _sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sample`, computed."""
        s_parts, p_parts = [], []
        for i, seg in enumerate(self.segments):
            cuts = [0.0, *seg.breaks, seg.length]
            for a, b in itertools.pairwise(cuts):
                m = max(1, math.ceil((b - a) / ds - 1e-9))
                u = a + (b - a) * np.arange(m) / m
                s_parts.append(self._start_s_list[i] + u)
                p_parts.append(seg.point_at(u))
        s_parts.append(np.array([self.length]))
        p_parts.append(self.segments[-1].end.reshape(1, 2).copy())
        return np.concatenate(s_parts), np.concatenate(p_parts)

    # ------------------------------------------------------------------ projection
    def project(self, point: Any, s_hint: Any = None, window: float | None = None) -> Any:
        """Nearest point of the path to ``point`` (2,) or points (M, 2) [m].

        Returns ``(s, offset, heading)``: floats for one point, (M,) arrays for many.
        ``s`` [m] (wrapped/clipped as ``point_at``), ``offset`` [m] signed (> 0 on the left),
        ``heading`` [rad] at ``s``. ``s_hint`` (float, or (M,) for many points) restricts the
        search to ``|s - s_hint| <= window`` (default ``search_window``) [m], measured along
        the path (wrapping on closed paths). Lines and arcs are projected in closed form,
        splines to within a few micrometres.
        """
        w = self.search_window if window is None else window
        if s_hint is not None and isinstance(s_hint, _REAL) and math.isfinite(s_hint):
            if type(point) is np.ndarray:
                if point.shape == (2,):
                    x, y = point.tolist()
                    return self._project_one(float(x), float(y), float(s_hint), w)
            elif (
                isinstance(point, tuple | list)
                and len(point) == 2
                and all(isinstance(v, _REAL) for v in point)
            ):
                return self._project_one(float(point[0]), float(point[1]), float(s_hint), w)
        pts = np.asarray(point, dtype=np.float64)
        single = pts.ndim == 1
        if pts.shape[-1:] != (2,) or pts.ndim > 2:
            raise ValueError(f"project: point must have shape (2,) or (M, 2), got {pts.shape}")
        pts = pts.reshape(-1, 2)
        bad = ~np.isfinite(pts).all(axis=1)
        if bad.any():
            raise ValueError(
                f"project: point {int(np.argmax(bad))} is not finite: "
                f"{pts[int(np.argmax(bad))].tolist()}"
            )
        hints = None
        if s_hint is not None:
            hints = np.broadcast_to(np.asarray(s_hint, dtype=np.float64), (len(pts),))
            if not np.isfinite(hints).all():
                raise ValueError("project: s_hint must be finite [m]")
        s, off, head = project_many(self, pts, hints, check_positive("window", w, "m"))
        if single:
            return float(s[0]), float(off[0]), float(head[0])
        return s, off, head

    def project_point(self, x: float, y: float, s_hint: float) -> tuple[float, float, float]:
        """:meth:`project` of one point ``(x, y)`` [m] near a finite ``s_hint`` [m] within the
        default window: ``(s, offset, heading)`` as floats, without :meth:`project`'s argument
        handling (the path trackers' hot path)."""
        return self._project_one(x, y, s_hint, self.search_window)

    def _project_one(self, x: float, y: float, h: float, w: float) -> tuple[float, float, float]:
        """One point near ``s = h``: plain-float hot path (compiled for lines and arcs:
        :func:`~mobrob_gym.paths.path_kernels.project_one_on_lines_and_arcs`, the same
        arithmetic as the Python below)."""
        if self._projection_args is not None:
            s, off, head = project_one_on_lines_and_arcs(x, y, h, w, self._projection_args)
            if s < 0.0:
                raise ValueError(f"project: point ({x}, {y}) or s_hint {h} is not finite")
            return s, off, head
        return self._project_one_python(x, y, h, w)

    def _project_one_python(
        self, x: float, y: float, h: float, w: float
    ) -> tuple[float, float, float]:
        """:meth:`_project_one` over the segment objects (splines; the compiled one's
        reference)."""
        length = self.length
        if self.closed:
            if w + w >= length:
                ivs: tuple[tuple[float, float], ...] = ((0.0, length),)
            else:
                h %= length
                lo, hi = h - w, h + w
                if lo < 0.0:
                    ivs = ((0.0, hi), (lo + length, length))
                elif hi > length:
                    ivs = ((lo, length), (0.0, hi - length))
                else:
                    ivs = ((lo, hi),)
        else:
            h = 0.0 if h < 0.0 else (length if h > length else h)
            ivs = ((h - w if h > w else 0.0, h + w if h + w < length else length),)
        s0, lens, segs, n = self._start_s_list, self._lengths_list, self.segments, self._n
        best, bi, bu = math.inf, -1, 0.0
        for a, b in ivs:
            i = bisect_right(s0, a) - 1
            i = 0 if i < 0 else (n - 1 if i >= n else i)
            while i < n:
                sa = s0[i]
                if sa > b:
                    break
                lo = a - sa
                hi = b - sa
                seg_len = lens[i]
                lo = lo if lo > 0.0 else 0.0
                hi = hi if hi < seg_len else seg_len
                if lo <= hi:
                    u, d2 = segs[i].project_scalar(x, y, lo, hi)
                    if d2 < best:
                        best, bi, bu = d2, i, u
                i += 1
        if bi < 0:
            raise ValueError(f"project: point ({x}, {y}) or s_hint {h} is not finite")
        seg = segs[bi]
        qx, qy, tx, ty = seg.frame_scalar(bu)
        s = s0[bi] + bu
        if bu >= lens[bi]:
            tx, ty = self.tables.end_tangent_list[bi]
            if bi + 1 < n:
                s, heading = s0[bi + 1], self._start_heading_list[bi + 1]
            elif self.closed:
                s, heading = 0.0, self._start_heading_list[0]
            else:
                heading = seg.end_heading
        elif bu <= 0.0:
            heading = self._start_heading_list[bi]
            tx, ty = self.tables.start_tangent_list[bi]
        else:
            heading = math.atan2(ty, tx)
        if heading >= math.pi:
            heading -= TAU
        d = math.sqrt(best)
        return s, (d if tx * (y - qy) - ty * (x - qx) >= 0.0 else -d), heading

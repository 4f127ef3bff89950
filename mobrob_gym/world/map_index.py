"""Spatial indexes of a map's segments: the same distances and free-space answers, fewer pairs.

Drawing one episode's clutter and people tests thousands of candidate points against every
wall, region edge and centre-line segment; most of those pairs are far apart. Two indexes
make the same comparisons on the same floats for the pairs that can matter only:

- :class:`SegmentGrid`: square cells of side ``cell`` [m] over the segments' bounding box
  grown by ``reach`` [m]; each cell lists every segment whose bounding box, grown by
  ``reach`` plus a guard of :data:`GUARD`, overlaps the cell. ``grid.nearest(points)`` is
  :func:`~mobrob_gym.world.map_geometry.point_segment_distance` wherever that is at most
  ``reach``, and a value above ``reach`` (possibly ``inf``) elsewhere: a segment within
  ``reach`` of a point is listed in the point's cell, and the distance of a listed segment
  is the same expression on the same rows (the minimum of a set of floats does not depend on
  the order). So a comparison ``distance > c`` or ``distance - a >= c`` with a threshold
  below ``reach`` answers as the full scan does.
- :class:`EdgeBands`: horizontal bands of height ``band`` [m]; each band lists the edges
  whose y-range overlaps it (plus the guard). An edge crosses the horizontal line through a
  point only if its y-range holds the point's y, so the even-odd crossing count over the
  point's band is the count over all edges.

:class:`IndexedFreeTest` is :class:`~mobrob_gym.world.placement_kernels.FreeTest` (and so
``Map.is_free``) on both indexes; ``tests/world/test_map_index.py`` compares the answers
with the full scans bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel
from mobrob_gym.world.map_geometry import _segment_rows, ring_edges, segment_sq

__all__ = ["GUARD", "EdgeBands", "IndexedFreeTest", "SegmentGrid"]

GUARD = 1e-6  # grown bounding boxes beyond the reach: covers the cell arithmetic's rounding [m]
_MAX_CELLS = 1_000_000  # cells of one grid at most; coarser cells beyond [-]


@kernel
def _count_cells(ix0, ix1, iy0, iy1, nx, counts):  # pragma: no cover - compiled
    """``counts[c + 1]`` += 1 for every cell ``c = iy * nx + ix`` of every item's inclusive
    range ``[ix0, ix1] x [iy0, iy1]``."""
    for s in range(ix0.shape[0]):
        for iy in range(iy0[s], iy1[s] + 1):
            for ix in range(ix0[s], ix1[s] + 1):
                counts[iy * nx + ix + 1] += 1


@kernel
def _fill_cells(ix0, ix1, iy0, iy1, nx, start, fill, items):  # pragma: no cover - compiled
    """``items[start[c]:start[c + 1]]``: the items of cell ``c``, in item order (``fill``: a
    zeroed work array of one counter per cell)."""
    for s in range(ix0.shape[0]):
        for iy in range(iy0[s], iy1[s] + 1):
            for ix in range(ix0[s], ix1[s] + 1):
                c = iy * nx + ix
                items[start[c] + fill[c]] = s
                fill[c] += 1


@inline_kernel
def _cell_of(v, v0, inv, n):  # pragma: no cover - compiled
    """The cell index of coordinate ``v`` on an axis of ``n`` cells from ``v0``, clamped."""
    f = (v - v0) * inv
    if not f >= 0.0:  # below, or NaN
        return 0
    if f >= n:
        return n - 1
    return int(f)


@inline_kernel
def _nearest_sq(x, y, c, rows, start, items):  # pragma: no cover - compiled
    """Squared distance from ``(x, y)`` to the nearest segment listed in cell ``c`` (inf if
    none): ``rows[j]`` = start point, direction, 1 / squared length."""
    best = math.inf
    for q in range(start[c], start[c + 1]):
        d2 = segment_sq(x, y, rows, items[q])
        if d2 < best:
            best = d2
    return best


@kernel
def grid_nearest(p, rows, start, items, x0, y0, inv, nx, ny, out):  # pragma: no cover
    """``out[i]``: distance from ``p[i]`` to the nearest segment (``rows`` as in
    :func:`~mobrob_gym.world.map_geometry._distance_to_segments`) listed in its cell
    (``inf`` where none; NaN for NaN), the expression of ``_distance_to_segments``."""
    for i in range(p.shape[0]):
        px = p[i, 0]
        py = p[i, 1]
        if px != px or py != py:
            out[i] = math.nan
            continue
        c = _cell_of(py, y0, inv, ny) * nx + _cell_of(px, x0, inv, nx)
        out[i] = math.sqrt(_nearest_sq(px, py, c, rows, start, items))


@inline_kernel
def _free_at(  # pragma: no cover - compiled
    x, y, bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid, clearance
):
    """:func:`~mobrob_gym.world.placement_kernels.free_mask` of one point ``(x, y)``, the
    crossings counted over the edges of the point's band (``b_start``, ``b_items``: the
    bands' lists, from ``b_y0`` [m], ``b_inv`` bands per metre, ``nb`` bands) and the wall
    distance over its cell of ``grid`` (the :class:`SegmentGrid`'s tables ``(rows, start,
    items, x0, y0, inv, nx, ny)``, a reach of at least ``clearance``; no rows: no walls)."""
    rows, start, items, x0, y0, inv, nx, ny = grid
    ok = x > bounds[0] and x < bounds[2] and y > bounds[1] and y < bounds[3]
    if ok and edges.shape[0]:
        crossings = 0
        b = _cell_of(y, b_y0, b_inv, nb)
        for q in range(b_start[b], b_start[b + 1]):
            k = b_items[q]
            y1 = edges[k, 1]
            if (y1 > y) != (edges[k, 3] > y) and x < edges[k, 0] + (y - y1) * slope[k]:
                crossings += 1
        ok = crossings % 2 == 1
    if ok and rows.shape[0]:
        c = _cell_of(y, y0, inv, ny) * nx + _cell_of(x, x0, inv, nx)
        ok = math.sqrt(_nearest_sq(x, y, c, rows, start, items)) > clearance
    return ok


@kernel
def indexed_free_mask(  # pragma: no cover - compiled
    p, bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid, clearance, out
):
    """``out[i]``: is ``p[i]`` free (:func:`_free_at`)?"""
    for i in range(p.shape[0]):
        out[i] = _free_at(p[i, 0], p[i, 1], bounds, edges, slope, b_start, b_items, b_y0,
                          b_inv, nb, grid, clearance)  # fmt: skip


@kernel
def indexed_all_free(  # pragma: no cover - compiled
    p, bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid, clearance, out
):
    """``out[k]``: are all points ``p[k]`` (K, P, 2) free (:func:`_free_at`)? Stops at the
    first that is not."""
    for k in range(p.shape[0]):
        ok = True
        for i in range(p.shape[1]):
            if not _free_at(p[k, i, 0], p[k, i, 1], bounds, edges, slope, b_start, b_items,
                            b_y0, b_inv, nb, grid, clearance):  # fmt: skip
                ok = False
                break
        out[k] = ok


def _csr(ix0, ix1, iy0, iy1, nx: int, n_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """The cells' item lists as ``(start (n_cells + 1,), items)`` (compressed rows)."""
    counts = np.zeros(n_cells + 1, dtype=np.int64)
    _count_cells(ix0, ix1, iy0, iy1, nx, counts)
    start = np.cumsum(counts)
    items = np.empty(int(start[-1]), dtype=np.int64)
    _fill_cells(ix0, ix1, iy0, iy1, nx, start, np.zeros(n_cells, dtype=np.int64), items)
    return start, items


def _region_edges(map: object) -> np.ndarray:
    """``ring_edges(list(map.region))``: a :class:`~mobrob_gym.world.map_model.Map`'s own
    copy (made when it was built, from the same rings), else made here."""
    edges = getattr(map, "_region_edges", None)
    return ring_edges(list(map.region)) if edges is None else edges


class SegmentGrid:
    """Segments ``(S, 4)`` [m] bucketed for the nearest distance within ``reach`` [m] (see
    the module docstring); ``cell`` [m] the cells' side (coarser where the grid would exceed
    ``_MAX_CELLS``)."""

    def __init__(self, segments: np.ndarray, reach: float, cell: float = 0.25) -> None:
        if not (math.isfinite(reach) and reach >= 0.0):
            raise ValueError(f"reach must be finite and >= 0 [m], got {reach!r}")
        if not (math.isfinite(cell) and cell > 0.0):
            raise ValueError(f"cell must be finite and > 0 [m], got {cell!r}")
        s = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
        if not np.all(np.isfinite(s)):
            raise ValueError("segments must be finite [m]; found NaN or inf")
        self.reach = float(reach)
        self.rows = _segment_rows(s) if s.shape[0] else np.zeros((0, 5))
        grow = self.reach + GUARD
        if s.shape[0]:
            lo_x = np.minimum(s[:, 0], s[:, 2]) - grow
            hi_x = np.maximum(s[:, 0], s[:, 2]) + grow
            lo_y = np.minimum(s[:, 1], s[:, 3]) - grow
            hi_y = np.maximum(s[:, 1], s[:, 3]) + grow
            x0, y0 = float(lo_x.min()), float(lo_y.min())
            span = max(float(hi_x.max()) - x0, float(hi_y.max()) - y0)
        else:
            lo_x = hi_x = lo_y = hi_y = np.zeros(0)
            x0 = y0 = span = 0.0
        cell = max(float(cell), span / math.sqrt(_MAX_CELLS))
        inv = 1.0 / cell
        nx = max(1, math.floor((float(hi_x.max(initial=x0)) - x0) * inv) + 1)
        ny = max(1, math.floor((float(hi_y.max(initial=y0)) - y0) * inv) + 1)
        clamp = np.clip  # the same clamping as the kernels' _cell_of
        ix0 = clamp(np.floor((lo_x - x0) * inv), 0, nx - 1).astype(np.int64)
        ix1 = clamp(np.floor((hi_x - x0) * inv), 0, nx - 1).astype(np.int64)
        iy0 = clamp(np.floor((lo_y - y0) * inv), 0, ny - 1).astype(np.int64)
        iy1 = clamp(np.floor((hi_y - y0) * inv), 0, ny - 1).astype(np.int64)
        self.start, self.items = _csr(ix0, ix1, iy0, iy1, nx, nx * ny)
        self.origin = (x0, y0)
        self.shape = (ny, nx)
        self.tables = (self.rows, self.start, self.items, x0, y0, inv, nx, ny)

    def nearest(self, points: np.ndarray) -> np.ndarray:
        """``(M,)`` [m]: ``point_segment_distance(points, segments)`` where that is at most
        ``reach``; above ``reach`` elsewhere (``inf`` without segments)."""
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        out = np.full(p.shape[0], np.inf)
        if p.shape[0] and self.rows.shape[0]:
            grid_nearest(p, *self.tables, out)
        return out


class EdgeBands:
    """Edges ``(E, 4)`` [m] listed per horizontal band of height ``band`` [m] that their
    y-range (grown by :data:`GUARD`) overlaps (see the module docstring)."""

    def __init__(self, edges: np.ndarray, band: float = 0.25) -> None:
        e = np.asarray(edges, dtype=np.float64).reshape(-1, 4)
        lo = np.minimum(e[:, 1], e[:, 3]) - GUARD
        hi = np.maximum(e[:, 1], e[:, 3]) + GUARD
        y0 = float(lo.min()) if e.shape[0] else 0.0
        span = float(hi.max()) - y0 if e.shape[0] else 0.0
        band = max(float(band), span / _MAX_CELLS)
        inv = 1.0 / band
        nb = max(1, math.floor(span * inv) + 1)
        i0 = np.clip(np.floor((lo - y0) * inv), 0, nb - 1).astype(np.int64)
        i1 = np.clip(np.floor((hi - y0) * inv), 0, nb - 1).astype(np.int64)
        zero = np.zeros_like(i0)
        self.start, self.items = _csr(zero, zero, i0, i1, 1, nb)
        self.tables = (self.start, self.items, y0, inv, nb)


class IndexedFreeTest:
    """``test(points (M, 2), clearance=0.0) -> (M,) bool``: ``map.is_free`` of ``map`` (as
    :class:`~mobrob_gym.world.placement_kernels.FreeTest`), through a :class:`SegmentGrid` of
    the walls of reach ``reach`` [m] and :class:`EdgeBands` of the region's edges; a
    clearance above ``reach`` scans all walls (:func:`placement_kernels.free_mask
    <mobrob_gym.world.placement_kernels.free_mask>`)."""

    def __init__(self, map: object, reach: float = 0.5) -> None:
        self.map = map
        self._bounds = np.asarray(map.bounds, dtype=np.float64)
        edges = np.ascontiguousarray(_region_edges(map), dtype=np.float64)
        edges = edges.reshape(-1, 4)
        x1, y1, x2, y2 = edges.T
        dy = y2 - y1
        self._edges = edges
        self._slope = np.divide(x2 - x1, dy, out=np.zeros_like(x1), where=dy != 0)
        self._bands = EdgeBands(edges).tables
        walls = np.asarray(map.walls, dtype=np.float64).reshape(-1, 4)
        self._grid = SegmentGrid(walls, reach)
        self.reach = self._grid.reach
        # what the compiled tests take (the arguments of _free_at after the point)
        self.tables = (self._bounds, self._edges, self._slope, *self._bands, self._grid.tables)

    def __call__(self, points: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        out = np.empty(p.shape[0], dtype=np.bool_)
        if not math.isfinite(clearance) or clearance < 0.0:
            raise ValueError(f"clearance must be >= 0 [m], got {clearance!r}")
        if clearance > self.reach:
            from mobrob_gym.world.placement_kernels import free_mask

            rows = self._grid.rows
            free_mask(p, self._bounds, self._edges, self._slope, rows, float(clearance), out)
            return out
        indexed_free_mask(
            p, self._bounds, self._edges, self._slope, *self._bands, self._grid.tables,
            float(clearance), out,
        )  # fmt: skip
        return out

    def all_free(self, groups: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        """``(K,)`` bool: are all points of ``groups`` ``(K, P, 2)`` free, i.e.
        ``self(groups.reshape(-1, 2), clearance).reshape(K, P).all(axis=1)`` (each group's
        test stops at its first point that is not)."""
        g = np.ascontiguousarray(np.asarray(groups, dtype=np.float64))
        if g.ndim != 3 or g.shape[2] != 2:
            raise ValueError(f"groups must be a (K, P, 2) array [m], got {g.shape}")
        if clearance > self.reach or not g.shape[1]:
            return self(g.reshape(-1, 2), clearance).reshape(g.shape[:2]).all(axis=1)
        out = np.empty(g.shape[0], dtype=np.bool_)
        indexed_all_free(
            g, self._bounds, self._edges, self._slope, *self._bands, self._grid.tables,
            float(clearance), out,
        )  # fmt: skip
        return out

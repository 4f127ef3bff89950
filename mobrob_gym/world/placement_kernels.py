"""Compiled geometric tests of the realistic world's placement: free space and boxes.

Drawing one episode's clutter and people (:mod:`~mobrob_gym.world.clutter`,
:mod:`~mobrob_gym.world.people`) tests a few thousand candidate points against the map: in
the region (even-odd), clear of the walls, inside a box. In numpy each test is a handful of
small array operations over points x edges; at reset that cost 30 to 300 ms on a corridor map.
The kernels here make the same comparisons on the same floats in one pass, so the answers
are the same booleans (``tests/world/test_placement_kernels.py`` compares them with
:meth:`Map.is_free <mobrob_gym.world.map_model.Map.is_free>` and the numpy box test).

:class:`FreeTest` is :meth:`Map.is_free` of one map, with the map's tables built once.
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel
from mobrob_gym.world.map_geometry import _distance_to_segments, _segment_rows
from mobrob_gym.world.map_index import IndexedFreeTest, _region_edges

__all__ = ["FreeTest", "boxes_containing", "free_mask", "inside_boxes"]

# clearances up to this go through the indexed test (mobrob_gym.world.map_index: the same
# booleans; people test at their radius plus half a lane step) [m]
_INDEXED_REACH = 0.5


@kernel
def free_mask(p, bounds, edges, slope, rows, clearance, out):  # pragma: no cover - compiled
    """``out[i]``: point ``p[i]`` (M, 2) is strictly inside ``bounds`` (xmin, ymin, xmax,
    ymax), inside the region (an odd number of crossings of ``edges`` (E, 4) with
    ``slope`` (E,) ``dx/dy``, 0 for a level edge; no edges: everywhere) and farther than
    ``clearance`` [m] from every wall (``rows``: the walls as ``_segment_rows``)."""
    for i in range(p.shape[0]):
        x = p[i, 0]
        y = p[i, 1]
        ok = x > bounds[0] and x < bounds[2] and y > bounds[1] and y < bounds[3]
        if ok and edges.shape[0]:
            crossings = 0
            for k in range(edges.shape[0]):
                y1 = edges[k, 1]
                if (y1 > y) != (edges[k, 3] > y) and x < edges[k, 0] + (y - y1) * slope[k]:
                    crossings += 1
            ok = crossings % 2 == 1
        if ok and rows.shape[0]:
            ok = _distance_to_segments(x, y, rows) > clearance
        out[i] = ok


@inline_kernel
def contains_any(points, corners, k):  # pragma: no cover - compiled
    """Does any of ``points`` (P, 2) lie strictly inside box ``corners[k]`` (4, 2) (convex,
    counter-clockwise: left of all four edges)?"""
    for q in range(points.shape[0]):
        px = points[q, 0]
        py = points[q, 1]
        inside = True
        for j in range(4):
            n = (j + 1) % 4
            ex = corners[k, n, 0] - corners[k, j, 0]
            ey = corners[k, n, 1] - corners[k, j, 1]
            cross = ex * (py - corners[k, j, 1]) - ey * (px - corners[k, j, 0])
            if not cross > 0.0:
                inside = False
                break
        if inside:
            return True
    return False


@kernel
def inside_boxes(points, corners, out):  # pragma: no cover - compiled
    """``out[k]``: does any of ``points`` (P, 2) lie strictly inside box ``k`` of ``corners``
    (K, 4, 2) (:func:`contains_any`)?"""
    for k in range(corners.shape[0]):
        out[k] = contains_any(points, corners, k)


class FreeTest:
    """``test(points (M, 2), clearance=0.0) -> (M,) bool``: :meth:`Map.is_free` of ``map``
    (strictly inside bounds, in the region, farther than ``clearance`` [m] from the walls),
    compiled, the map's tables made once."""

    def __init__(self, map: object) -> None:
        self.map = map
        self._bounds = np.asarray(map.bounds, dtype=np.float64)
        edges = np.ascontiguousarray(_region_edges(map), dtype=np.float64)
        x1, y1, x2, y2 = edges.T
        dy = y2 - y1
        self._edges = edges
        self._slope = np.divide(x2 - x1, dy, out=np.zeros_like(x1), where=dy != 0)
        walls = np.asarray(map.walls, dtype=np.float64).reshape(-1, 4)
        self._rows = _segment_rows(walls) if walls.shape[0] else np.zeros((0, 5))
        self._indexed = IndexedFreeTest(map, reach=_INDEXED_REACH)
        # the indexed test's tables, for compiled callers at clearances up to indexed_reach
        self.indexed_reach = _INDEXED_REACH
        self.indexed_tables = self._indexed.tables

    def __call__(self, points: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        out = np.empty(p.shape[0], dtype=np.bool_)
        if not math.isfinite(clearance) or clearance < 0.0:
            raise ValueError(f"clearance must be >= 0 [m], got {clearance!r}")
        if clearance <= _INDEXED_REACH:
            return self._indexed(p, clearance)
        free_mask(p, self._bounds, self._edges, self._slope, self._rows, float(clearance), out)
        return out


def boxes_containing(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """``(K,)`` bool: does any of ``points`` (P, 2) lie inside box ``k`` of ``corners``
    (K, 4, 2)? (:func:`inside_boxes` on contiguous float64 copies.)"""
    c = np.ascontiguousarray(corners, dtype=np.float64).reshape(-1, 4, 2)
    p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(c.shape[0], dtype=np.bool_)
    if p.shape[0] and c.shape[0]:
        inside_boxes(p, c, out)
    return out

"""Compiled tests of one batch of clutter candidates: the first that fits, in one call.

:func:`~mobrob_gym.world.clutter.place_clutter` draws a batch of candidate items (numpy draws,
unchanged) and needs the first of them, in batch order, that passes every test of its module
docstring. In numpy that was a dozen array calls and index look-ups per batch over all the
candidates still in the running; here one pass visits the candidates in order, stops at the
first that passes, and makes the same comparisons on the same floats:

1. the start: ``hypot(x - sx, y - sy) >= start_clearance``;
2. the items placed before: ``hypot(...) - placed_r - reach >= gap`` for each;
3. the path: the centre line's distance through its :class:`~.map_index.SegmentGrid` (the
   expression of ``grid_nearest``), less ``inner``, ``>= path_clearance``;
4. the map's free space at the centre (``map_index._free_at``, clearance 0);
5. a cylinder: the walls' distance (their grid) ``> r + wall_gap``;
   a box: only the first ``max_boxes`` candidates that pass 1-4 go on (the numpy code kept
   the first eighth of a batch's), then its outline (``t`` along each edge) free at
   ``wall_gap``, no wall end and no centre-line point inside it (the cross products of
   ``placement_kernels.inside_boxes``), and the least distance from the centre line's points
   to its four edges (``map_geometry._distance_to_segments`` on ``_segment_rows``' rows)
   ``>= path_clearance``.

Candidate ``i`` passes here exactly when it passed every array test there, so the index
returned is the one the numpy code placed (``tests/world/test_clutter_kernels.py`` runs the
numpy reference beside it on many maps and seeds).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel
from mobrob_gym.world.map_geometry import _distance_to_segments
from mobrob_gym.world.map_index import _cell_of, _free_at, _nearest_sq
from mobrob_gym.world.placement_kernels import contains_any

__all__ = ["first_box", "first_cylinder"]


@inline_kernel
def _grid_distance(x, y, grid):  # pragma: no cover - compiled
    """``SegmentGrid.nearest`` of one finite point: the distance to the nearest segment
    listed in its cell (``inf`` when none)."""
    rows, start, items, x0, y0, inv, nx, ny = grid
    if not rows.shape[0]:
        return math.inf
    c = _cell_of(y, y0, inv, ny) * nx + _cell_of(x, x0, inv, nx)
    return math.sqrt(_nearest_sq(x, y, c, rows, start, items))


@inline_kernel
def _candidate(i, s, off, side, line):  # pragma: no cover - compiled
    """Candidate ``i``'s centre: ``_CentreLine.beside``'s point for the draws ``s[i]`` (arc
    length [m]), ``off[i]`` (distance off the line [m]) and ``side[i]`` (< 0.5: left), the
    same floats; ``line`` = ``(centre, cum, tangent, normal, last)``."""
    centre, cum, tangent, normal, last = line
    k = np.searchsorted(cum, s[i], side="right") - 1
    k = min(max(k, 0), last)
    o = off[i] * (1.0 if side[i] < 0.5 else -1.0)
    along = s[i] - cum[k]
    x = centre[k, 0] + tangent[k, 0] * along
    y = centre[k, 1] + tangent[k, 1] * along
    return x + o * normal[k, 0], y + o * normal[k, 1]


@inline_kernel
def _cheap_tests(  # pragma: no cover - compiled
    x, y, reach, inner, start, start_clearance, placed, gap, path_grid, path_clearance, free
):
    """Tests 1-4 of the module docstring for the candidate at ``(x, y)``."""
    if not math.hypot(x - start[0], y - start[1]) >= start_clearance:
        return False
    for q in range(placed.shape[0]):
        d = math.hypot(x - placed[q, 0], y - placed[q, 1])
        if not d - placed[q, 2] - reach >= gap:
            return False
    if not _grid_distance(x, y, path_grid) - inner >= path_clearance:
        return False
    bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid = free
    return _free_at(x, y, bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid, 0.0)


@kernel
def first_cylinder(  # pragma: no cover - compiled
    s, off, side, line, r, start, start_clearance, placed, gap, path_grid, path_clearance,
    free, wall_grid, wall_gap, out_c,
):  # fmt: skip
    """The index of the first cylinder of radius ``r[i]`` [m] at the candidate centres of
    the draws ``s``, ``off``, ``side`` (:func:`_candidate`) that passes every test (the
    module docstring), -1 if none; its centre goes to ``out_c`` (2,). ``placed`` (m, 3) the
    placed items' circumscribed circles, ``path_grid`` / ``wall_grid`` the
    ``SegmentGrid.tables`` of the centre line and of the walls, ``free`` the
    ``IndexedFreeTest``'s tables."""
    for i in range(s.shape[0]):
        x, y = _candidate(i, s, off, side, line)
        if not _cheap_tests(x, y, r[i], r[i], start, start_clearance, placed, gap, path_grid,
                            path_clearance, free):  # fmt: skip
            continue
        if _grid_distance(x, y, wall_grid) > r[i] + wall_gap:
            out_c[0] = x
            out_c[1] = y
            return i
    return -1


_SX = (-0.5, 0.5, 0.5, -0.5)  # a box's corners along its heading, in sides [-]
_SY = (-0.5, -0.5, 0.5, 0.5)  # and across it [-]


@kernel
def first_box(  # pragma: no cover - compiled
    s, off, side, line, a, b, cos_th, sin_th, reach, max_boxes, start, start_clearance,
    placed, gap, path_grid, path_clearance, free, t, wall_gap, ends, out_c, out_corners,
):  # fmt: skip
    """The index of the first box (sides ``a``, ``b`` [m], heading of cosine ``cos_th`` and
    sine ``sin_th``, circumscribed radius ``reach`` [m]) at the candidate centres of the
    draws ``s``, ``off``, ``side`` (:func:`_candidate`) that passes every test (the module
    docstring), -1 if none; its centre goes to ``out_c`` (2,) and its corners (counter-
    clockwise, ``clutter._box_corners``' floats) to ``out_corners`` (4, 2). Only the first
    ``max_boxes`` that pass tests 1-4 are tested further. ``t`` the outline's sample
    fractions along each edge, ``ends`` the wall ends (E, 2); the centre line's points are
    ``line[0]``; the rest as in :func:`first_cylinder`."""
    bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid = free
    centre = line[0]
    rows = np.empty((4, 5))
    corners = np.empty((1, 4, 2))
    tried = 0
    for i in range(s.shape[0]):
        if tried >= max_boxes:
            return -1
        x, y = _candidate(i, s, off, side, line)
        if not _cheap_tests(x, y, reach[i], 0.5 * min(a[i], b[i]), start, start_clearance,
                            placed, gap, path_grid, path_clearance, free):  # fmt: skip
            continue
        tried += 1
        ux = cos_th[i]
        uy = sin_th[i]
        for j in range(4):  # c + (sx a) u + (sy b) v, v = (-uy, ux): _box_corners' order
            pa = _SX[j] * a[i]
            pb = _SY[j] * b[i]
            corners[0, j, 0] = x + pa * ux + pb * -uy
            corners[0, j, 1] = y + pa * uy + pb * ux
        ok = True
        for j in range(4):  # the outline, free at wall_gap
            n = (j + 1) % 4
            ax = corners[0, j, 0]
            ay = corners[0, j, 1]
            dx = corners[0, n, 0] - ax
            dy = corners[0, n, 1] - ay
            for k in range(t.shape[0]):
                if not _free_at(ax + t[k] * dx, ay + t[k] * dy, bounds, edges, slope, b_start,
                                b_items, b_y0, b_inv, nb, grid, wall_gap):  # fmt: skip
                    ok = False
                    break
            if not ok:
                break
        if not ok or contains_any(ends, corners, 0) or contains_any(centre, corners, 0):
            continue
        for j in range(4):  # the box's edges as _segment_rows' rows
            n = (j + 1) % 4
            ax = corners[0, j, 0]
            ay = corners[0, j, 1]
            ex = corners[0, n, 0] - ax
            ey = corners[0, n, 1] - ay
            ee = ex * ex + ey * ey
            rows[j, 0] = ax
            rows[j, 1] = ay
            rows[j, 2] = ex
            rows[j, 3] = ey
            rows[j, 4] = 1.0 / ee if ee > 0 else 0.0
        for q in range(centre.shape[0]):
            if not _distance_to_segments(centre[q, 0], centre[q, 1], rows) >= path_clearance:
                ok = False
                break
        if ok:
            out_c[0] = x
            out_c[1] = y
            out_corners[:, :] = corners[0]
            return i
    return -1

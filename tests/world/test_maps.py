"""Maps: validation, free space, and the corridor / rooms / open / symmetric generators."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import TRACK_NAMES, make_track, random_polyline_track, random_track
from mobrob_gym.world.maps import (
    Map,
    centre_line,
    corridor_map,
    make_map,
    open_map,
    point_segment_distance,
    rooms_map,
    symmetric_map,
)

ROOM = np.array([[-2, -2, 2, -2], [2, -2, 2, 2], [2, 2, -2, 2], [-2, 2, -2, -2]], float)
BOUNDS = (-2.0, -2.0, 2.0, 2.0)


def _crossings(a: np.ndarray, b: np.ndarray) -> int:
    """Number of proper crossings between segments ``a (n, 4)`` and ``b (m, 4)``."""

    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (
            q[..., 0] - o[..., 0]
        )

    p1, p2 = a[:, None, :2], a[:, None, 2:]
    q1, q2 = b[None, :, :2], b[None, :, 2:]
    hit = (cross(p1, p2, q1) * cross(p1, p2, q2) < -1e-12) & (
        cross(q1, q2, p1) * cross(q1, q2, p2) < -1e-12
    )
    return int(np.count_nonzero(hit))


def _along(walls: np.ndarray, h: float = 0.01) -> np.ndarray:
    pts = [
        w[:2]
        + np.linspace(0, 1, max(2, math.ceil(math.hypot(*(w[2:] - w[:2])) / h) + 1))[:, None]
        * (w[2:] - w[:2])
        for w in walls
    ]
    return np.vstack(pts)


def _segments(pts: np.ndarray, closed: bool) -> np.ndarray:
    ends = np.vstack((pts, pts[:1])) if closed else pts
    return np.hstack((ends[:-1], ends[1:]))


# ------------------------------------------------------------------ validation, free space


def test_bad_walls_name_the_index():
    walls = ROOM.copy()
    walls[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"walls\[2\]"):
        Map(walls, np.zeros((0, 2)), BOUNDS)
    walls = ROOM.copy()
    walls[3, 2:] = walls[3, :2]
    with pytest.raises(ValueError, match=r"walls\[3\] has zero length"):
        Map(walls, np.zeros((0, 2)), BOUNDS)
    with pytest.raises(ValueError, match=r"walls\[1\]"):
        Map(np.vstack((ROOM[:1], [0, 0, np.inf, 1])), np.zeros((0, 2)), BOUNDS)
    with pytest.raises(ValueError, match=r"walls must be an \(N, 4\)"):
        Map(np.zeros((3, 3)), np.zeros((0, 2)), BOUNDS)


def test_bad_bounds_landmarks_region():
    with pytest.raises(ValueError, match="xmin < xmax"):
        Map(ROOM, np.zeros((0, 2)), (2.0, -2.0, -2.0, 2.0))
    with pytest.raises(ValueError, match=r"bounds\.ymax"):
        Map(ROOM, np.zeros((0, 2)), (-2.0, -2.0, 2.0, float("nan")))
    with pytest.raises(ValueError, match=r"landmarks\[1\]"):
        Map(ROOM, np.array([[0.0, 0.0], [np.nan, 1.0]]), BOUNDS)
    with pytest.raises(ValueError, match=r"region\[0\] must have at least 3"):
        Map(ROOM, np.zeros((0, 2)), BOUNDS, region=(np.zeros((2, 2)),))


def test_is_free_and_distance_in_a_room_with_a_hole():
    hole = np.array([[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]])
    hole_walls = np.hstack((hole, np.roll(hole, -1, axis=0)))
    m = Map(
        np.vstack((ROOM, hole_walls)),
        np.zeros((0, 2)),
        BOUNDS,
        region=(np.array([[-2, -2], [2, -2], [2, 2], [-2, 2]], float), hole),
    )
    pts = np.array([[0, 0], [1.9, 0], [0.75, 0.75], [3, 0], [-1.5, -1.5]], float)
    np.testing.assert_allclose(
        m.distance_to_walls(pts[[0, 1, 4]]), [math.hypot(0.5, 0.5), 0.1, 0.5]
    )
    assert m.is_free(pts).tolist() == [True, True, False, False, True]
    assert m.is_free(pts, clearance=0.3).tolist() == [True, False, False, False, True]


def test_free_space_sample_is_free_seeded_and_fails_clearly():
    m = Map(ROOM, np.zeros((0, 2)), BOUNDS)
    a = m.free_space_sample(np.random.default_rng(3), 500, clearance=0.5)
    b = m.free_space_sample(np.random.default_rng(3), 500, clearance=0.5)
    assert a.shape == (500, 2) and np.array_equal(a, b)
    assert m.is_free(a, 0.5).all() and np.abs(a).max() < 1.5
    # uniform over the free square [-1.5, 1.5]^2: mean near 0, std near 3 / sqrt(12)
    np.testing.assert_allclose(a.mean(axis=0), 0.0, atol=0.15)
    np.testing.assert_allclose(a.std(axis=0), 3 / math.sqrt(12), rtol=0.1)
    with pytest.raises(ValueError, match="no free space"):
        m.free_space_sample(np.random.default_rng(0), 10, clearance=2.5)


# ------------------------------------------------------------------ corridor


@pytest.mark.parametrize("name", TRACK_NAMES)
def test_corridor_map_of_named_tracks(name):
    path = make_track(name)
    d, tol = 1.0, 0.01
    m = corridor_map(path, d, np.random.default_rng(0), tol=tol)
    pts, closed, _ = centre_line(path, 0.01)
    # the centre line is free, with clearance at least the corridor (and wall_distance - tol)
    assert m.is_free(pts, clearance=path.corridor).all()
    assert m.distance_to_walls(pts).min() >= d - tol - 1e-9
    # every wall point lies at the requested distance from the centre line (within tol)
    dist = point_segment_distance(_along(m.walls), _segments(pts, closed))
    assert dist.min() >= d - tol - 1e-9 and dist.max() <= d + tol + 1e-9
    # walls cross neither the centre line nor each other
    assert _crossings(m.walls, _segments(pts, closed)) == 0
    assert _crossings(m.walls, m.walls) == 0
    # walls form closed loops: every end is another wall's start
    starts = {tuple(np.round(w[:2], 9)) for w in m.walls}
    assert all(tuple(np.round(w[2:], 9)) in starts for w in m.walls)
    # closed: an outer loop and at least one inner one; open: one loop with end caps
    assert len(m.region) >= 2 if closed else len(m.region) == 1
    # beyond the walls is not free; landmarks lie inside the corridor
    s = np.linspace(0, path.length, 50, endpoint=False)
    h = path.heading_at(s)
    out = path.point_at(s) + 1.3 * d * np.column_stack((-np.sin(h), np.cos(h)))
    far = point_segment_distance(out, _segments(pts, closed)) > d + tol
    assert not m.is_free(out[far]).any()
    assert m.landmarks.shape == (8, 2) and m.is_free(m.landmarks).all()


@pytest.mark.parametrize("seed", range(6))
def test_corridor_map_of_random_tracks_that_come_close_to_themselves(seed):
    rng = np.random.default_rng(seed)
    make = random_track if seed % 2 else random_polyline_track
    path = make(rng, length=25.0, self_clearance=0.0)  # legs may pass within 2 d: holes merge
    d, tol = 0.6, 0.01
    m = corridor_map(path, d, rng, tol=tol)
    pts, closed, _ = centre_line(path, 0.01)
    assert m.is_free(pts, clearance=d - tol).all()
    dist = point_segment_distance(_along(m.walls), _segments(pts, closed))
    assert dist.min() >= d - tol - 1e-9 and dist.max() <= d + tol + 1e-9
    assert _crossings(m.walls, m.walls) == 0


def test_corridor_tight_curve_is_clipped_not_self_intersecting():
    # a U-turn of radius 0.3 [m] with walls at 0.8 [m]: the inner offset would loop
    a = np.linspace(-np.pi / 2, np.pi / 2, 40)
    centre = np.vstack(
        ([[0.0, -0.3]], np.column_stack((3 + 0.3 * np.cos(a), 0.3 * np.sin(a))), [[0.0, 0.3]])
    )
    m = corridor_map(centre, 0.8, closed=False)
    assert _crossings(m.walls, m.walls) == 0
    pts, _, _ = centre_line(centre, 0.01, closed=False)
    dist = point_segment_distance(_along(m.walls), _segments(pts, False))
    assert dist.min() >= 0.8 - 0.01 - 1e-9 and dist.max() <= 0.8 + 0.01 + 1e-9
    assert len(m.region) == 1 and m.is_free(pts, 0.78).all()


def test_corridor_sharp_polyline_corner_and_array_input():
    square = np.array([[0, 0], [6, 0], [6, 6], [0, 6]], float)
    m = corridor_map(square, 1.0, closed=True)
    # the outer loop has round corners (radius 1 about the vertex), the inner one a sharp one
    assert m.is_free(np.array([[6.6, -0.6]])).all()  # within 1 of the corner vertex
    assert not m.is_free(np.array([[6.8, -0.8]])).any()  # beyond it
    assert m.is_free(np.array([[0.97, 0.97]])).all()
    assert not m.is_free(np.array([[1.03, 1.03]])).any()  # the inner corner is at (1, 1)


# ------------------------------------------------------------------ rooms, open, symmetric


@pytest.mark.parametrize("name", ["line", "figure_eight", "hairpin", "slalom"])
def test_rooms_map_keeps_the_path_clear(name):
    path = make_track(name)
    m = rooms_map(path, np.random.default_rng(1), wall_distance=0.8)
    pts, _, _ = centre_line(path, 0.01)
    assert m.is_free(pts, clearance=0.8).all()
    assert m.walls.shape[0] > 4  # more than the outer box


def test_rooms_map_cuts_doorways_where_the_path_crosses_a_wall():
    path = make_track("line", scale=2.0)  # straight along +x from the origin, 16 m
    y0 = float(path.point_at(0.0)[1])
    m = rooms_map(
        path,
        np.random.default_rng(2),
        wall_distance=0.6,
        merge_prob=0.0,
        n_clutter=0,
        room_size=(3.0, 4.0),
    )
    xmin, _, xmax, _ = m.bounds
    vertical = m.walls[
        (np.abs(m.walls[:, 0] - m.walls[:, 2]) < 1e-12)
        & (m.walls[:, 0] > xmin + 1e-6)
        & (m.walls[:, 0] < xmax - 1e-6)
    ]
    lines = np.unique(np.round(vertical[:, 0], 9))
    assert lines.size >= 3  # rooms along the path
    for x in lines:
        pieces = vertical[np.isclose(vertical[:, 0], x)]
        lo = np.minimum(pieces[:, 1], pieces[:, 3])
        hi = np.maximum(pieces[:, 1], pieces[:, 3])
        below, above = hi[hi < y0], lo[lo > y0]
        assert below.size and above.size  # wall on both sides of the path ...
        gap = above.min() - below.max()  # ... with a doorway between
        assert 2 * 0.6 < gap < 2 * 0.6 + 0.2
        assert not ((lo < y0) & (hi > y0)).any()


def test_open_map_pillars_and_beacons_away_from_the_path():
    path = make_track("circle")
    m = open_map(path, np.random.default_rng(4), wall_distance=1.0, n_pillars=6)
    pts, _, _ = centre_line(path, 0.01)
    assert m.is_free(pts, clearance=1.0).all()
    assert m.walls.shape[0] == 4 + 4 * 6 and len(m.region) == 7
    lm_dist = point_segment_distance(m.landmarks, _segments(pts, True))
    assert m.landmarks.shape[0] == 8 and lm_dist.min() >= 1.0 - 1e-9
    assert m.is_free(m.landmarks).all()


def _canonical(walls: np.ndarray) -> np.ndarray:
    ends = walls.reshape(-1, 2, 2).round(9) + 0.0
    a, b = ends[:, 0], ends[:, 1]
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    lo = np.where(swap[:, None], b, a)
    hi = np.where(swap[:, None], a, b)
    rows = np.hstack((lo, hi))
    return rows[np.lexsort(rows.T[::-1])]


@pytest.mark.parametrize("track", [None, "s_curve", "figure_eight"])
def test_symmetric_map_equals_its_half_turn(track):
    path = None if track is None else make_track(track)
    m = symmetric_map(path, np.random.default_rng(5), wall_distance=0.8)
    xmin, ymin, xmax, ymax = m.bounds
    r = m.rotated(math.pi, about=((xmin + xmax) / 2, (ymin + ymax) / 2))
    assert m.walls.shape[0] > 4
    np.testing.assert_allclose(_canonical(r.walls), _canonical(m.walls), atol=1e-9)
    lm = np.sort(m.landmarks.round(9).view("f8,f8"), axis=0)
    np.testing.assert_allclose(
        np.sort(r.landmarks.round(9).view("f8,f8"), axis=0).view(float), lm.view(float), atol=1e-9
    )
    np.testing.assert_allclose(r.bounds, m.bounds, atol=1e-9)
    if path is not None:
        pts, _, _ = centre_line(path, 0.01)
        assert m.is_free(pts, clearance=0.8).all()


def test_make_map_dispatches_and_names_bad_keys():
    path = make_track("s_curve")
    rng = np.random.default_rng(0)
    for kind in ("corridor", "rooms", "open", "symmetric"):
        m = make_map(kind, path, rng, wall_distance=0.9, n_landmarks=6)
        assert m.name == kind and m.landmarks.shape[0] == 6
    with pytest.raises(ValueError, match="did you mean 'rooms'"):
        make_map("room", path, rng)
    with pytest.raises(ValueError, match="did you mean 'n_landmarks'"):
        make_map("corridor", path, rng, n_landmark=3)
    with pytest.raises(ValueError, match="pass rng"):
        rooms_map(path, None)


def test_generators_are_seeded():
    path = make_track("zigzag")
    for kind in ("corridor", "rooms", "open", "symmetric"):
        a = make_map(kind, path, np.random.default_rng(9))
        b = make_map(kind, path, np.random.default_rng(9))
        assert np.array_equal(a.walls, b.walls) and np.array_equal(a.landmarks, b.landmarks)


def test_maps_module_re_exports_the_split_modules():
    from mobrob_gym.world import map_generators, map_geometry, map_model, maps

    for name in maps.__all__:
        assert hasattr(maps, name), name
    assert maps.Map is map_model.Map
    assert maps.make_map is map_generators.make_map and maps.MAP_KINDS is map_generators.MAP_KINDS
    assert maps.point_segment_distance is map_geometry.point_segment_distance
    assert maps.centre_line is map_geometry.centre_line


def test_ring_helpers():
    from mobrob_gym.world.map_geometry import (
        inside_even_odd,
        rect,
        ring_area,
        ring_edges,
        simplify_ring,
        square,
    )

    sq = square(1.0, 1.0, 0.5)
    assert np.array_equal(sq, rect(0.5, 0.5, 1.5, 1.5))
    assert ring_area(sq) == pytest.approx(1.0) and ring_area(sq[::-1]) == pytest.approx(-1.0)
    edges = ring_edges([rect(-2, -2, 2, 2), sq])
    assert edges.shape == (8, 4) and np.array_equal(edges[3], [-2, 2, -2, -2])
    inside = inside_even_odd(np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 0.0]]), edges)
    assert inside.tolist() == [True, False, False]  # the square is a hole in the big ring
    dense = np.column_stack((np.linspace(0, 1, 11), np.zeros(11)))
    ring = np.vstack((dense, [[1.0, 1.0], [0.0, 1.0]]))
    assert simplify_ring(ring, 1e-6).shape == (4, 2)  # collinear points dropped


def test_point_segment_distance_matches_the_numpy_expression():
    rng = np.random.default_rng(7)
    segs = rng.uniform(-3, 3, (57, 4))
    segs[5, 2:] = segs[5, :2]  # a zero-length segment (a point)
    pts = rng.uniform(-4, 4, (400, 2))
    ax, ay = segs[:, 0], segs[:, 1]
    ex, ey = segs[:, 2] - ax, segs[:, 3] - ay
    ee = ex * ex + ey * ey
    inv = np.divide(1.0, ee, out=np.zeros_like(ee), where=ee > 0)
    wx, wy = pts[:, :1] - ax, pts[:, 1:] - ay
    t = np.clip((wx * ex + wy * ey) * inv, 0.0, 1.0)
    want = np.sqrt(((wx - t * ex) ** 2 + (wy - t * ey) ** 2).min(axis=1))
    assert np.array_equal(point_segment_distance(pts, segs), want)
    assert np.all(np.isinf(point_segment_distance(pts, np.zeros((0, 4)))))
    assert np.isnan(point_segment_distance(np.array([[np.nan, 0.0]]), segs)[0])
    assert point_segment_distance(np.array([[0.0, 1.0]]), ROOM)[0] == pytest.approx(1.0)


def _rdp_reference(points: np.ndarray, tol: float) -> np.ndarray:
    """The numpy Ramer-Douglas-Peucker the compiled one replaced."""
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
            keep[i + 1 + k] = True
            stack.extend(((i, i + 1 + k), (i + 1 + k, j)))
    return np.flatnonzero(keep)


def _level_crossing_reference(a, b, centre, d):
    """The numpy bisection the compiled one replaced."""
    from mobrob_gym.world.map_geometry import point_segment_distance

    lo, hi = np.zeros(a.shape[0]), np.ones(a.shape[0])
    step = b - a
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        far = point_segment_distance(a + mid[:, None] * step, centre) >= d
        lo, hi = np.where(far, mid, lo), np.where(far, hi, mid)
    return a + lo[:, None] * step


def test_compiled_rdp_and_level_crossing_equal_their_numpy_references():
    from mobrob_gym.world.map_geometry import _level_crossing, _rdp

    rng = np.random.default_rng(8)
    for n in (2, 3, 10, 200):
        walk = np.cumsum(rng.normal(0, 0.1, (n, 2)), axis=0)
        walk[n // 2] = walk[0] if n > 3 else walk[n // 2]  # a closed chord (length 0) too
        for tol in (0.0, 0.01, 0.1):
            assert np.array_equal(_rdp(walk, tol), _rdp_reference(walk, tol))
    centre = np.column_stack([np.arange(6.0), np.zeros(6), np.arange(1.0, 7.0), np.ones(6)])
    a = np.column_stack([rng.uniform(0, 6, 50), rng.uniform(2.0, 3.0, 50)])  # >= 1 m away
    b = np.column_stack([rng.uniform(0, 6, 50), rng.uniform(-0.2, 0.5, 50)])  # near the line
    got = _level_crossing(a, b, centre, 0.8)
    assert np.array_equal(got, _level_crossing_reference(a, b, centre, 0.8))

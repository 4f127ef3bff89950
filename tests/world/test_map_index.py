"""mobrob_gym/world/map_index.py: the indexed distances and free-space test give the full
scans' answers bit for bit (the distances where they are within the reach, the booleans
everywhere)."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.paths import make_track, random_track
from mobrob_gym.world.map_geometry import point_segment_distance
from mobrob_gym.world.map_index import IndexedFreeTest, SegmentGrid
from mobrob_gym.world.maps import make_map
from mobrob_gym.world.placement_kernels import FreeTest

_RANDOM = {"min_turn_radius": 0.6, "length": 10.0, "bounds": (-4, -4, 4, 4), "corridor": 0.5,
           "margin": 0.5, "self_clearance": 2.2}  # fmt: skip
_MAPS = ("name", "m")


def _ids(v: object) -> str:
    return v if isinstance(v, str) else ""


def _maps():
    named = make_track("figure_eight", corridor=0.5)
    rnd = random_track(np.random.default_rng(5), **_RANDOM)
    for kind in ("corridor", "rooms", "open", "symmetric"):
        yield kind, make_map(kind, named, np.random.default_rng(3), wall_distance=1.0)
    yield "corridor-random", make_map("corridor", rnd, np.random.default_rng(4), wall_distance=1.0)


def _points(m, n: int, rng: np.random.Generator) -> np.ndarray:
    """Uniform points over the bounds (and beyond), and points on and near the walls."""
    xmin, ymin, xmax, ymax = m.bounds
    pts = np.column_stack((rng.uniform(xmin - 2, xmax + 2, n), rng.uniform(ymin - 2, ymax + 2, n)))
    w = m.walls[rng.integers(0, m.walls.shape[0], n)]
    t = rng.uniform(0.0, 1.0, (n, 1))
    on = w[:, :2] + t * (w[:, 2:] - w[:, :2])
    near = on + rng.normal(0.0, 0.05, (n, 2))
    ends = m.walls.reshape(-1, 2)
    pts = np.vstack((pts, on, near, ends))
    pts[:4] = (np.nan, 0.0), (np.inf, 0.0), (xmin, ymin), (0.0, -np.inf)
    return pts


@pytest.mark.parametrize(_MAPS, list(_maps()), ids=_ids)
def test_indexed_free_test_is_map_is_free(name, m):
    pts = _points(m, 3000, np.random.default_rng(0))
    test = IndexedFreeTest(m, reach=0.5)
    full = FreeTest(m)
    for clearance in (0.0, 0.02, 0.25, 0.5, 0.8):  # 0.8: beyond the reach, the full scan
        expected = m.is_free(pts, clearance)
        np.testing.assert_array_equal(full(pts, clearance), expected)
        np.testing.assert_array_equal(test(pts, clearance), expected)
        assert 0 < expected.sum() < pts.shape[0]
    with pytest.raises(ValueError, match="clearance"):
        test(pts, -0.1)


@pytest.mark.parametrize("reach", [0.0, 0.3, 1.2])
@pytest.mark.parametrize(_MAPS, list(_maps()), ids=_ids)
def test_segment_grid_distances_are_exact_within_the_reach(name, m, reach):
    pts = _points(m, 2000, np.random.default_rng(1))[4:]
    for segs in (m.walls, m.walls[:3]):
        grid = SegmentGrid(segs, reach, cell=0.2)
        got = grid.nearest(pts)
        expected = point_segment_distance(pts, segs)
        near = expected <= reach
        assert near.any()
        np.testing.assert_array_equal(got[near], expected[near])  # bit for bit
        assert np.all(got[~near] > reach)
        assert np.all(got >= expected)


def test_segment_grid_edge_cases():
    assert np.all(np.isinf(SegmentGrid(np.zeros((0, 4)), 1.0).nearest(np.zeros((3, 2)))))
    grid = SegmentGrid(np.array([[0.0, 0.0, 0.0, 0.0]]), 1.0)  # a point segment
    got = grid.nearest(np.array([[0.6, 0.8], [np.nan, 0.0]]))
    np.testing.assert_array_equal(got, [1.0, np.nan])
    with pytest.raises(ValueError, match="reach"):
        SegmentGrid(np.zeros((1, 4)), -1.0)
    with pytest.raises(ValueError, match="finite"):
        SegmentGrid(np.array([[0.0, np.nan, 1.0, 1.0]]), 1.0)


@pytest.mark.parametrize(_MAPS, list(_maps()), ids=_ids)
def test_all_free_is_the_groups_of_the_point_test(name, m):
    rng = np.random.default_rng(2)
    pts = _points(m, 1500, rng)[4:]
    uniform, near = pts[:1496], pts[1496:]
    mixed = np.vstack((uniform, near[rng.permutation(near.shape[0])[:1496]]))
    groups = mixed[rng.permutation(mixed.shape[0])].reshape(-1, 2, 2)  # pairs: some all free
    test = IndexedFreeTest(m, reach=0.3)
    for clearance in (0.0, 0.02, 0.4):  # 0.4: beyond the reach
        expected = m.is_free(groups.reshape(-1, 2), clearance).reshape(-1, 2).all(axis=1)
        np.testing.assert_array_equal(test.all_free(groups, clearance), expected)
        assert 0 < expected.sum() < expected.size
    assert test.all_free(np.zeros((4, 0, 2))).all()


def test_ring_edges_and_the_maps_own_copy_are_the_rolled_rings():
    """ring_edges joins each ring to itself shifted by one vertex (np.roll's values), and the
    free tests take a Map's copy made at construction: the same edges as built afresh."""
    from mobrob_gym.paths import make_track
    from mobrob_gym.world.map_geometry import ring_edges
    from mobrob_gym.world.map_index import _region_edges
    from mobrob_gym.world.maps import make_map

    rng = np.random.default_rng(5)
    rings = [rng.uniform(-3, 3, (k, 2)) for k in (3, 4, 17)]
    want = np.concatenate([np.hstack((r, np.roll(r, -1, axis=0))) for r in rings])
    np.testing.assert_array_equal(ring_edges(rings), want)
    assert ring_edges([]).shape == (0, 4)
    path = make_track("figure_eight", corridor=0.5)
    for kind in ("corridor", "rooms"):
        m = make_map(kind, path, np.random.default_rng(1), wall_distance=1.0)
        np.testing.assert_array_equal(_region_edges(m), ring_edges(list(m.region)))

    class Plain:  # not a Map: no copy of its own
        region = tuple(rings)

    np.testing.assert_array_equal(_region_edges(Plain()), want)

"""mobrob_gym/world/clutter_kernels.py: the compiled first-fit of a batch of clutter
candidates places the very items of the numpy batch tests it replaced (kept here as the
reference, ``_reference_place_clutter``), on many maps, configs and seeds, bit for bit, and
leaves the generator in the same state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import make_track, random_track
from mobrob_gym.world.clutter import (
    _BATCHES,
    _BOX_SHARE,
    _REACH_MARGIN,
    Clutter,
    ClutterConfig,
    _box_corners,
    _CentreLine,
    _segs,
    place_clutter,
)
from mobrob_gym.world.map_geometry import point_segment_distance
from mobrob_gym.world.map_index import IndexedFreeTest, SegmentGrid
from mobrob_gym.world.maps import make_map
from mobrob_gym.world.placement_kernels import boxes_containing
from mobrob_gym.world.realism import centre_polyline


def _reference_place_clutter(cfg, world_map, centre, rng, start_xy=(np.inf, np.inf)):
    """place_clutter as it was before the compiled first-fit: a dozen numpy calls per batch
    over all the candidates still in the running (strict=False)."""
    if cfg.count == 0:
        return Clutter.empty()
    walls = np.asarray(world_map.walls, dtype=np.float64)
    ends = walls.reshape(-1, 2)
    is_free = IndexedFreeTest(world_map, reach=cfg.wall_gap)
    reach = max(cfg.cylinder_radius[1], 0.5 * cfg.box_side[1]) + _REACH_MARGIN
    to_path = SegmentGrid(_segs(centre), cfg.path_clearance + reach).nearest
    to_walls = SegmentGrid(walls, cfg.wall_gap + reach).nearest
    start = np.asarray(start_xy, dtype=np.float64).reshape(2)
    placed = np.zeros((0, 3))
    boxes, circles = [], []
    kinds = rng.random(cfg.count) < cfg.cylinder_fraction
    line = _CentreLine(centre)
    for cyl in kinds:
        for n in _BATCHES:
            c = line.beside(rng, cfg.path_clearance, n)
            if cyl:
                r = rng.uniform(*cfg.cylinder_radius, n)
                reach = inner = r
            else:
                a = rng.uniform(*cfg.box_side, n)
                b = rng.uniform(*cfg.box_side, n)
                th = rng.uniform(0.0, 0.5 * math.pi, n)
                reach = 0.5 * np.hypot(a, b)
                inner = 0.5 * np.minimum(a, b)
            ok = np.hypot(c[:, 0] - start[0], c[:, 1] - start[1]) >= cfg.start_clearance
            if placed.shape[0]:
                dist = np.hypot(
                    c[:, None, 0] - placed[None, :, 0], c[:, None, 1] - placed[None, :, 1]
                )
                ok &= np.all(dist - placed[None, :, 2] - reach[:, None] >= cfg.gap, axis=1)
            idx = np.flatnonzero(ok)
            if idx.size:
                near = to_path(c[idx]) - inner[idx]
                idx = idx[near >= cfg.path_clearance]
            if idx.size:
                idx = idx[is_free(c[idx], 0.0)]
            if idx.size and cyl:
                idx = idx[to_walls(c[idx]) > r[idx] + cfg.wall_gap]
            elif idx.size:
                idx = idx[: n // _BOX_SHARE]
                corners = _box_corners(c[idx], a[idx], b[idx], th[idx])
                k = math.ceil(cfg.box_side[1] / 0.1) + 1
                t = np.linspace(0.0, 1.0, k)[None, None, :, None]
                nxt = np.roll(corners, -1, axis=1)
                outline = corners[:, :, None, :] + t * (nxt - corners)[:, :, None, :]
                good = is_free.all_free(outline.reshape(idx.size, -1, 2), cfg.wall_gap)
                for points in (ends, centre):
                    alive = np.flatnonzero(good)
                    if alive.size and points.shape[0]:
                        good[alive] = ~boxes_containing(points, corners[alive])
                for q in np.flatnonzero(good):
                    edges = np.concatenate((corners[q], np.roll(corners[q], -1, axis=0)), axis=1)
                    good[q] = point_segment_distance(centre, edges).min() >= cfg.path_clearance
                    if good[q]:
                        break
                idx, corners = idx[good], corners[good]
            ok = np.zeros(n, dtype=bool)
            ok[idx] = True
            hit = np.flatnonzero(ok)
            if hit.size:
                i = int(hit[0])
                placed = np.vstack((placed, (c[i, 0], c[i, 1], reach[i])))
                if cyl:
                    circles.append((c[i, 0], c[i, 1], r[i]))
                else:
                    boxes.append(corners[0])
                break
    return Clutter(np.array(boxes).reshape(-1, 4, 2), np.array(circles).reshape(-1, 3))


_CONFIGS = [
    ClutterConfig(count=4),  # v1's default
    ClutterConfig(count=12, cylinder_fraction=0.2, gap=0.05),  # crowded: later batches
    ClutterConfig(count=6, cylinder_fraction=0.0, box_side=(0.5, 1.2), path_clearance=0.3),
    ClutterConfig(count=6, cylinder_fraction=1.0, wall_gap=0.1, start_clearance=3.0),
]


@pytest.mark.parametrize("kind", ["corridor", "rooms", "open"])
@pytest.mark.parametrize("cfg", _CONFIGS)
def test_compiled_first_fit_places_the_numpy_reference_items(kind, cfg):
    placed = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        path = (
            random_track(rng, length=25.0, corridor=0.5)
            if seed % 2
            else make_track("figure_eight", corridor=0.5)
        )
        world_map = make_map(kind, path, np.random.default_rng(seed), wall_distance=1.0)
        centre, _ = centre_polyline(path)
        start = centre[0] if seed % 3 else (np.inf, np.inf)
        a, b = np.random.default_rng(100 + seed), np.random.default_rng(100 + seed)
        got = place_clutter(cfg, world_map, centre, a, start)
        want = _reference_place_clutter(cfg, world_map, centre, b, start)
        np.testing.assert_array_equal(got.boxes, want.boxes)
        np.testing.assert_array_equal(got.circles, want.circles)
        assert a.bit_generator.state == b.bit_generator.state
        placed += len(got)
    assert placed > 0  # the comparison saw items placed

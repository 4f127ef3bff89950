"""mobrob_gym/localisation/likelihood_field.py: the tiled stamp (walls pruned per block of
cells) gives the per-wall stamp's distances bit for bit, so the field is unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.localisation.likelihood_field import (
    LikelihoodField,
    stamp_wall_distances,
    stamp_wall_distances_tiled,
)
from mobrob_gym.paths import make_track, random_track
from mobrob_gym.world.maps import make_map

_RANDOM = {"min_turn_radius": 0.6, "length": 10.0, "bounds": (-4, -4, 4, 4), "corridor": 0.5,
           "margin": 0.5, "self_clearance": 2.2}  # fmt: skip


def _walls():
    rnd = random_track(np.random.default_rng(7), **_RANDOM)
    for k, kind in enumerate(("corridor", "rooms", "open", "symmetric")):
        for path in (rnd, make_track("figure_eight", corridor=0.5)):
            m = make_map(kind, path, np.random.default_rng(k), wall_distance=1.0)
            yield m.walls, m.bounds
    yield np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]]), (-1.0, -1.0, 2.0, 2.0)  # points
    yield np.array([[0.0, 0.0, 3.0, 0.0], [0.0, 0.0, 3.0, 0.0]]), (-1.0, -1.0, 4.0, 1.0)  # twins


@pytest.mark.parametrize("tile", [1, 3, 8, 64])
@pytest.mark.parametrize(("res", "sigma"), [(0.05, 0.2), (0.1, 0.05), (0.03, 0.5)])
def test_tiled_stamp_is_the_per_wall_stamp_bit_for_bit(tile, res, sigma):
    for walls, bounds in _walls():
        f = LikelihoodField(walls, bounds, max_range=4.0, resolution=res, sigma_hit=sigma)
        ny, nx = f.shape
        x0, y0 = f.origin
        expected = np.full((ny, nx), f.far_distance)
        stamp_wall_distances(f.walls, x0, y0, res, f.far_distance, expected)
        got = np.empty((ny, nx))
        n = f.walls.shape[0]
        stamp_wall_distances_tiled(f.walls, x0, y0, res, f.far_distance, got, tile,
                                   np.empty(n, dtype=np.int64), np.empty(n))  # fmt: skip
        np.testing.assert_array_equal(got, expected)
        assert (expected < f.far_distance).any()

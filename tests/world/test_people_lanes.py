"""mobrob_gym/world/people.py: the lane profiles from the compiled free runs
(people_kernels.free_runs) are the numpy cumprod-of-free-tests profiles bit for bit, so the
people are placed and walk as before."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.paths import make_track, random_track
from mobrob_gym.world.maps import make_map
from mobrob_gym.world.people import People, PeopleConfig
from mobrob_gym.world.realism import centre_polyline


@pytest.mark.parametrize("kind", ["corridor", "rooms", "open"])
@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"count": 6, "lane_offset": (0.5, 2.5), "radius": 0.3},
        {"count": 3, "lane_offset": (0.15, 0.6), "radius": 0.15, "min_offset": 0.1},
    ],
)
def test_compiled_lane_profiles_are_the_numpy_profiles(kind, kw):
    cfg = PeopleConfig(**{"count": 4, **kw})
    for seed in range(4):
        path = (
            random_track(np.random.default_rng(seed), length=25.0, corridor=0.5)
            if seed % 2
            else make_track("figure_eight", corridor=0.5)
        )
        world_map = make_map(kind, path, np.random.default_rng(seed), wall_distance=1.0)
        centre, closed = centre_polyline(path)
        people = People(cfg, world_map, centre, closed, np.random.default_rng(seed))
        got = people._profile
        people._free.indexed_reach = -1.0  # the numpy branch: all the free tests, cumprod
        want = people._lane_profiles()
        np.testing.assert_array_equal(got, want)
        assert 0.0 < want.max() and (want < cfg.lane_offset[1] + 1e-9).all()

"""FreeSpaceSampler: the same points as Map.free_space_sample, and the trusted resampler."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.localisation.free_space import FreeSpaceSampler, supports_fast_sampling
from mobrob_gym.localisation.mcl_kernels import systematic_gather
from mobrob_gym.localisation.resampling import systematic_resample
from mobrob_gym.paths import make_track
from mobrob_gym.world.maps import Map, make_map


@pytest.fixture(scope="module")
def corridor() -> Map:
    return make_map("corridor", make_track("s_curve"), np.random.default_rng(0))


@pytest.mark.parametrize("clearance", [0.0, 0.12])
def test_is_free_equals_the_map_near_walls_too(room: Map, corridor: Map, clearance) -> None:
    rng = np.random.default_rng(1)
    for m in (room, corridor):
        fs = FreeSpaceSampler(m, clearance, cell=0.3)
        xmin, ymin, xmax, ymax = m.bounds
        pts = np.column_stack(
            [rng.uniform(xmin - 1, xmax + 1, 20000), rng.uniform(ymin - 1, ymax + 1, 20000)]
        )
        # and points right next to the walls, where the grid must defer to the exact test
        t = rng.uniform(0, 1, 4000)[:, None]
        w = m.walls[rng.integers(0, m.walls.shape[0], 4000)]
        near = w[:, :2] + t * (w[:, 2:] - w[:, :2]) + rng.normal(0, 0.15, (4000, 2))
        for p in (pts, near, np.array([[np.nan, 1.0], [xmin, ymin], [xmax, 0.5 * (ymin + ymax)]])):
            assert np.array_equal(fs.is_free(p), m.is_free(p, clearance))


@pytest.mark.parametrize("n", [1, 2, 7, 300])
def test_sample_is_draw_for_draw_the_maps(room: Map, corridor: Map, n) -> None:
    for m in (room, corridor):
        assert supports_fast_sampling(m)
        fs = FreeSpaceSampler(m, 0.05)
        a, b = np.random.default_rng(n), np.random.default_rng(n)
        for _ in range(5):
            assert np.array_equal(fs.sample(b, n), m.free_space_sample(a, n, 0.05))
        assert a.random() == b.random()  # the Generators are in the same state afterwards


def test_no_free_space_raises_like_the_map() -> None:
    boxed = Map(walls=np.array([[0, 0, 1, 0], [1, 0, 1, 1], [1, 1, 0, 1], [0, 1, 0, 0]], float),
                landmarks=np.zeros((0, 2)), bounds=(0.0, 0.0, 1.0, 1.0))  # fmt: skip
    fs = FreeSpaceSampler(boxed, clearance=0.6)
    with pytest.raises(ValueError, match="no free space"):
        fs.sample(np.random.default_rng(0), 3)
    with pytest.raises(ValueError, match="no free space"):
        boxed.free_space_sample(np.random.default_rng(0), 3, 0.6)


def test_duck_typed_maps_are_not_taken_over() -> None:
    class Custom(Map):
        def free_space_sample(self, rng, n, clearance=0.0):
            return np.zeros((n, 2))

    m = Custom(walls=np.zeros((0, 4)), landmarks=np.zeros((0, 2)), bounds=(0, 0, 1, 1))
    assert not supports_fast_sampling(m)
    assert not supports_fast_sampling(object())


def test_the_filters_compiled_resampling_is_the_checked_systematic_one() -> None:
    """MCL resamples with systematic_gather on one rng.random() draw: the particles that
    systematic_resample's indexes pick, from the same draw."""
    rng = np.random.default_rng(3)
    for n in (1, 5, 300):
        w = rng.random(n) ** 4
        w /= w.sum()
        p = rng.normal(size=(n, 3))
        a, b = np.random.default_rng(n), np.random.default_rng(n)
        got = np.empty_like(p)
        systematic_gather(p, w, b.random(), got)
        assert np.array_equal(got, p[systematic_resample(w, a)])

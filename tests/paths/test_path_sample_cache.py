"""mobrob_gym/paths/path.py: ``Path.sample`` keeps its last few samplings; a kept one gives
the same arrays as a fresh computation, as copies, and the store stays bounded."""

from __future__ import annotations

import numpy as np

from mobrob_gym.paths import make_track, random_track
from mobrob_gym.paths import path as path_module


def _random():
    return random_track(np.random.default_rng(3), min_turn_radius=0.6, length=10.0,
                        bounds=(-4, -4, 4, 4), corridor=0.5)  # fmt: skip


def test_a_kept_sampling_equals_a_fresh_one_and_is_a_copy():
    for make in (_random, lambda: make_track("figure_eight")):
        p = make()
        s1, x1 = p.sample(0.05)  # a miss
        x1[:] = 0.0  # the caller's copy: the kept one is untouched
        s2, x2 = p.sample(0.05)  # a hit
        fresh_s, fresh_x = make().sample(0.05)  # another path object: a miss
        np.testing.assert_array_equal(s2, fresh_s)
        np.testing.assert_array_equal(x2, fresh_x)
        np.testing.assert_array_equal(s1, s2)
        assert not np.array_equal(x1, x2)
        np.testing.assert_array_equal(p.sample(0.1)[1], make().sample(0.1)[1])


def test_the_kept_samplings_stay_bounded():
    p = make_track("circle")
    for k in range(3 * path_module._MAX_SAMPLINGS):
        p.sample(0.01 * (k + 1))
    assert len(p._samples) == path_module._MAX_SAMPLINGS
    np.testing.assert_array_equal(p.sample(0.01)[1], make_track("circle").sample(0.01)[1])

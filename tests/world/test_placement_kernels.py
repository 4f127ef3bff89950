"""mobrob_gym/world/placement_kernels.py: the compiled free-space and box tests give the same
booleans as Map.is_free and the numpy box test they replace in clutter and people placement."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.paths import make_track
from mobrob_gym.world.clutter import _box_corners, _inside_boxes
from mobrob_gym.world.maps import make_map
from mobrob_gym.world.placement_kernels import FreeTest, boxes_containing


@pytest.mark.parametrize("kind", ["corridor", "rooms", "open", "symmetric"])
def test_free_test_is_map_is_free(kind):
    path = make_track("figure_eight", corridor=0.5)
    m = make_map(kind, path, np.random.default_rng(3), wall_distance=1.0)
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = m.bounds
    pts = np.column_stack(
        (rng.uniform(xmin - 1, xmax + 1, 4000), rng.uniform(ymin - 1, ymax + 1, 4000))
    )
    pts[:3] = (np.nan, 0.0), (np.inf, 0.0), (xmin, ymin)  # non-finite, on the bound
    test = FreeTest(m)
    for clearance in (0.0, 0.05, 0.3):
        expected = m.is_free(pts, clearance)
        np.testing.assert_array_equal(test(pts, clearance), expected)
        assert 0 < expected.sum() < pts.shape[0]
    with pytest.raises(ValueError, match="clearance"):
        test(pts, -0.1)


def test_boxes_containing_is_the_numpy_box_test():
    rng = np.random.default_rng(1)
    c = rng.uniform(-2, 2, (50, 2))
    corners = _box_corners(c, rng.uniform(0.3, 0.6, 50), rng.uniform(0.3, 0.6, 50),
                           rng.uniform(0, np.pi / 2, 50))  # fmt: skip
    pts = rng.uniform(-2.5, 2.5, (40, 2))
    expected = _inside_boxes(pts, corners)
    np.testing.assert_array_equal(boxes_containing(pts, corners), expected)
    assert 0 < expected.sum() < 50
    assert not boxes_containing(np.zeros((0, 2)), corners).any()


def test_candidates_beside_the_centre_line_are_the_per_candidate_reference():
    """place_clutter draws its candidates through _CentreLine.beside (the pieces' tangents
    and normals made once); the points and the generator's state must be those of the
    per-candidate reference _beside, bit for bit."""
    from mobrob_gym.paths import random_track
    from mobrob_gym.world.clutter import _beside, _CentreLine

    centre = random_track(np.random.default_rng(2), length=15.0).sample(0.05)[1]
    centre = np.vstack((centre[:5], centre[4:5], centre[5:]))  # a zero-length piece
    seg = np.diff(centre, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    line = _CentreLine(centre)
    for n in (1, 64, 1216):
        a, b = np.random.default_rng(n), np.random.default_rng(n)
        got = line.beside(a, 0.6, n)
        np.testing.assert_array_equal(got, _beside(centre, seg, seg_len, cum, b, 0.6, n))
        assert a.random() == b.random()

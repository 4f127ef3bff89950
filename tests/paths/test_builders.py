"""Builders: polylines, filleted polylines (C1 arcs tangent to both legs), chains."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mobrob_gym.paths import chain_path, fillet_path, polyline_path
from mobrob_gym.paths.builders import max_fillet_radii

WP = [(0, 0), (4, 0), (5, 3), (1, 4), (-1, 2)]


def _c1(path) -> None:
    segs = path.segments
    pairs = list(itertools.pairwise(segs)) + ([(segs[-1], segs[0])] * path.closed)
    for a, b in pairs:
        assert np.allclose(a.end, b.start, atol=1e-9)
        assert abs(math.remainder(a.end_heading - b.start_heading, 2 * math.pi)) < 1e-9


@pytest.mark.parametrize("closed", [False, True])
def test_fillet_is_c1_and_tangent_to_the_legs(closed: bool) -> None:
    r = 0.6
    p = fillet_path(WP, r, closed=closed)
    _c1(p)
    arcs = [s for s in p.segments if s.kind == "arc"]
    assert len(arcs) == (5 if closed else 3)
    for arc in arcs:
        assert arc.radius == r
        assert np.allclose(arc.curvature_at([0.0, arc.length]), math.copysign(1 / r, arc.sweep))
    # Every line lies on a leg of the original polyline.
    poly = polyline_path(WP, closed=closed)
    for seg in p.segments:
        if seg.kind == "line":
            assert abs(poly.project(seg.point_at(0.5 * seg.length))[1]) < 1e-9
    # The arc at corner i is tangent to both legs: its distance to the corner point is
    # r / cos(turn / 2) - r.
    pts = np.asarray(WP, dtype=float)
    for arc in arcs:
        mid = arc.point_at(0.5 * arc.length)
        corner = pts[np.argmin(np.hypot(*(pts - mid).T))]
        half = 0.5 * abs(arc.sweep)
        assert np.linalg.norm(mid - corner) == pytest.approx(r / math.cos(half) - r, abs=1e-9)


def test_closed_fillet_starts_on_the_first_leg() -> None:
    sq = [(0, 0), (4, 0), (4, 4), (0, 4)]
    p = fillet_path(sq, 1.0, closed=True)
    assert np.allclose(p.point_at(0.0), [1.0, 0.0])
    assert p.heading_at(0.0) == pytest.approx(0.0)
    assert p.length == pytest.approx(4 * 2.0 + 2 * math.pi, abs=1e-9)


def test_radius_too_large_names_the_corner_and_the_limit() -> None:
    rmax = max_fillet_radii(WP)
    i = int(np.argmin(rmax))
    with pytest.raises(
        ValueError,
        match=rf"waypoints\[{i}\].*largest radius that fits there "
        rf"is {rmax[i]:.6g} m",
    ):
        fillet_path(WP, rmax[i] * 1.01)
    fillet_path(WP, rmax[i])  # exactly the limit fits (the line between vanishes)
    # A 90 degree corner between legs of 1 m and 4 m: tangent length r, so r <= 1.
    with pytest.raises(ValueError, match=r"waypoints\[1\].*is 1 m"):
        fillet_path([(0, 0), (1, 0), (1, 4)], 1.5)


def test_reversal_and_bad_radius() -> None:
    with pytest.raises(ValueError, match=r"waypoints\[1\].*turns back"):
        fillet_path([(0, 0), (2, 0), (1, 0)], 0.1)
    with pytest.raises(ValueError, match="radius must be > 0"):
        fillet_path(WP, -1.0)


def test_collinear_waypoints_need_no_arc() -> None:
    p = fillet_path([(0, 0), (1, 0), (2, 0), (2, 2)], 0.5)
    assert [s.kind for s in p.segments] == ["line", "line", "arc", "line"]
    assert p.length == pytest.approx(1.0 + 0.5 + 0.25 * math.pi + 1.5, abs=1e-9)


def test_chain_path() -> None:
    p = chain_path((1.0, 2.0, math.pi / 2), [("line", 1.0), ("arc", 0.5, -math.pi), ("line", 1.0)])
    assert np.allclose(p.point_at(p.length), [2.0, 2.0], atol=1e-12)
    assert p.heading_at(p.length) == pytest.approx(-math.pi / 2)
    _c1(p)
    with pytest.raises(ValueError, match=r"pieces\[0\]"):
        chain_path((0, 0, 0), [("spiral", 1.0)])
    with pytest.raises(ValueError, match="closing the loop"):
        chain_path((0, 0, 0), [("line", 1.0)], closed=True)

"""Spline segments: through the waypoints, arc-length parameterised, end conditions."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from mobrob_gym.paths import SplineSegment

WAYPOINTS = [(0, 0), (1.5, 0.2), (3, 1.5), (2.5, 3.5), (0.5, 4.0), (-1.0, 2.5)]


@pytest.mark.parametrize("closed", [False, True])
def test_passes_through_waypoints(closed: bool) -> None:
    sp = SplineSegment(WAYPOINTS, closed=closed)
    s_wp = np.array([0.0, *sp.breaks] + ([] if closed else [sp.length]))
    assert np.allclose(sp.point_at(s_wp), WAYPOINTS, atol=1e-9)


@pytest.mark.parametrize("closed", [False, True])
def test_arc_length_parameterisation(closed: bool) -> None:
    sp = SplineSegment(WAYPOINTS, closed=closed)
    s = np.linspace(0.0, sp.length, 50_001)
    chord = np.hypot(*np.diff(sp.point_at(s), axis=0).T)
    # Unit speed: consecutive samples ds apart are ds apart in the plane (1e-5 relative).
    assert np.allclose(chord / np.diff(s), 1.0, atol=1e-5)
    # The length agrees with a brute-force polyline length of the chord-length spline.
    assert chord.sum() == pytest.approx(sp.length, rel=1e-7)


def test_closed_spline_is_smooth_across_the_start() -> None:
    sp = SplineSegment(WAYPOINTS, closed=True)
    eps = 1e-7
    a, b = sp.length - eps, eps
    assert np.allclose(sp.point_at(a), sp.point_at(b), atol=1e-6)
    assert abs(math.remainder(float(sp.heading_at(a) - sp.heading_at(b)), 2 * math.pi)) < 1e-5
    assert float(sp.curvature_at(a)) == pytest.approx(float(sp.curvature_at(b)), abs=1e-4)


def test_end_headings_and_curvature_sign() -> None:
    sp = SplineSegment([(0, 0), (2, 0), (4, 2)], start_heading=0.0, end_heading=math.pi / 2)
    assert sp.start_heading == pytest.approx(0.0, abs=1e-9)
    assert sp.end_heading == pytest.approx(math.pi / 2, abs=1e-9)
    assert np.mean(sp.curvature_at(np.linspace(0, sp.length, 100))) > 0  # turns left
    # Curvature agrees with the heading's rate of change.
    s = np.linspace(0.2, sp.length - 0.2, 2001)
    dh = np.diff(np.unwrap(sp.heading_at(s))) / np.diff(s)
    k_mid = sp.curvature_at(0.5 * (s[1:] + s[:-1]))
    assert np.allclose(dh, k_mid, atol=2e-3)


def test_two_point_spline_is_a_line() -> None:
    sp = SplineSegment([(0, 0), (3, 4)])
    assert sp.length == pytest.approx(5.0, abs=1e-9)
    assert np.allclose(sp.curvature_at(np.linspace(0, 5, 11)), 0.0, atol=1e-9)


def test_pickle_round_trip() -> None:
    sp = SplineSegment(WAYPOINTS, closed=True)
    sp2 = pickle.loads(pickle.dumps(sp))
    s = np.linspace(0, sp.length, 77)
    assert np.array_equal(sp.point_at(s), sp2.point_at(s))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"waypoints": [(0, 0)]}, "at least 2"),
        ({"waypoints": [(0, 0), (1, 0)], "closed": True}, "at least 3"),
        ({"waypoints": [(0, 0), (1, 0), (1, 0), (2, 1)]}, r"waypoints\[2\] repeats"),
        ({"waypoints": [(0, 0), (1, math.nan)]}, r"waypoints\[1\] is not finite"),
        ({"waypoints": [(0, 0), (1, 1), (2, 0)], "closed": True, "start_heading": 0.0}, "open"),
        ({"waypoints": [(0, 0), (1, 1)], "ds": 0.0}, "ds"),
    ],
)
def test_bad_splines(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        SplineSegment(**kwargs)

"""Named tracks: exact lengths, start pose, scaling, continuity, unknown names."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mobrob_gym.paths import TRACK_NAMES, make_track

REQUIRED = {"line", "square", "circle", "figure_eight", "s_curve", "zigzag", "slalom", "hairpin"}
EXACT_LENGTHS = {
    "line": 8.0,
    "square": 16.0,
    "circle": 2 * math.pi * 2.0,
    "rounded_square": 8.0 + 2 * math.pi,
    "s_curve": 2.0 + 3 * math.pi,
    "hairpin": 8.0 + math.pi,
    "zigzag": 2.0 + 4 * 1.5 * math.sqrt(2.0),
    "figure_eight": 4 * 2.0 + 2 * 1.5 * (math.pi + 2 * math.asin(0.6)),
}


def test_names() -> None:
    assert REQUIRED <= set(TRACK_NAMES)
    assert isinstance(TRACK_NAMES, tuple)


@pytest.mark.parametrize("name", TRACK_NAMES)
@pytest.mark.parametrize("scale", [1.0, 0.5, 2.0])
def test_start_pose_length_and_scale(name: str, scale: float) -> None:
    p = make_track(name, scale=scale, corridor=0.3)
    assert np.allclose(p.point_at(0.0), [0.0, 0.0], atol=1e-12)
    assert p.heading_at(0.0) == pytest.approx(0.0, abs=1e-12)
    assert p.corridor == 0.3
    ref = make_track(name)
    assert p.length == pytest.approx(scale * ref.length, rel=1e-9)
    if name in EXACT_LENGTHS:
        assert p.length == pytest.approx(scale * EXACT_LENGTHS[name], abs=1e-9)
    if p.closed:
        assert np.allclose(p.point_at(p.length - 1e-9), [0.0, 0.0], atol=1e-6)


def test_circle_and_square_geometry() -> None:
    c = make_track("circle")
    s = np.linspace(0, c.length, 1001)
    assert np.allclose(np.hypot(*(c.point_at(s) - [0.0, 2.0]).T), 2.0, atol=1e-12)
    assert np.allclose(c.curvature_at(s), 0.5, atol=1e-12)
    sq = make_track("square")
    assert np.allclose(sq.vertices, [[0, 0], [4, 0], [4, 4], [0, 4]])


@pytest.mark.parametrize("name", [n for n in TRACK_NAMES if n not in ("square", "zigzag")])
def test_smooth_tracks_are_c1(name: str) -> None:
    p = make_track(name)
    segs = p.segments
    joins = list(itertools.pairwise(segs))
    if p.closed:
        joins.append((segs[-1], segs[0]))
    for a, b in joins:
        assert np.allclose(a.end, b.start, atol=1e-9)
        assert abs(math.remainder(a.end_heading - b.start_heading, 2 * math.pi)) < 1e-9
    s = np.linspace(0, p.length, 40_001)
    step = np.diff(np.unwrap(p.heading_at(s)))
    assert np.max(np.abs(step)) < 0.01  # no heading jumps anywhere


def test_sharp_tracks_have_corners() -> None:
    zz = make_track("zigzag")
    turns = np.degrees(np.diff(np.unwrap([s.start_heading for s in zz.segments])))
    assert np.allclose(np.abs(turns), [45, 90, 90, 90, 45])


def test_tight_enough_for_small_robots() -> None:
    for name in TRACK_NAMES:
        p = make_track(name)
        k = np.abs(p.curvature_at(np.linspace(0, p.length, 20_001)))
        assert k.max() <= 1.0 + 0.02  # min radius ~1 m or larger at scale 1
        x0, y0, x1, y1 = p.bounds
        assert max(x1 - x0, y1 - y0) <= 13.0


def test_unknown_and_bad_arguments() -> None:
    with pytest.raises(ValueError, match="did you mean 'circle'"):
        make_track("cirle")
    with pytest.raises(ValueError, match="scale must be > 0"):
        make_track("line", scale=0.0)
    with pytest.raises(ValueError, match=r"corridor must be >= 0 \[m\]"):
        make_track("line", corridor=-0.5)

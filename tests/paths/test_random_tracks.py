"""Random tracks: reproducible, curvature-limited, inside bounds, self-clearance, length."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import random_polyline_track, random_track

BOUNDS = (-6.0, -5.0, 7.0, 6.0)


def _min_self_distance(path, gap: float) -> float:
    s, pts = path.sample(0.02)
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    d[np.abs(s[:, None] - s[None, :]) < gap] = np.inf
    return float(d.min())


@pytest.mark.parametrize("seed", range(6))
def test_random_track_properties(seed: int) -> None:
    kw = dict(min_turn_radius=0.8, length=18.0, bounds=BOUNDS, corridor=0.4)
    p = random_track(np.random.default_rng(seed), **kw)
    q = random_track(np.random.default_rng(seed), **kw)
    assert p.to_spec() == q.to_spec()  # same seed, same track
    assert p.to_spec() != random_track(np.random.default_rng(seed + 100), **kw).to_spec()
    assert p.length == pytest.approx(18.0, abs=1e-9)
    assert np.allclose(p.point_at(0.0), [0, 0]) and p.heading_at(0.0) == 0.0
    s = np.linspace(0, p.length, 50_001)
    assert np.max(np.abs(p.curvature_at(s))) <= 1 / 0.8 + 1e-12
    # C1: no heading jumps.
    assert np.max(np.abs(np.diff(np.unwrap(p.heading_at(s))))) < 1.5 * (s[1] - s[0]) / 0.8
    pts = p.point_at(s)
    m = 0.4  # corridor
    assert pts[:, 0].min() >= BOUNDS[0] + m - 1e-9 and pts[:, 0].max() <= BOUNDS[2] - m + 1e-9
    assert pts[:, 1].min() >= BOUNDS[1] + m - 1e-9 and pts[:, 1].max() <= BOUNDS[3] - m + 1e-9
    clear = 4 * 0.4
    assert _min_self_distance(p, 0.5 * math.pi * clear + 0.1) >= clear - 1e-6


@pytest.mark.parametrize("seed", range(6))
def test_random_polyline_track_properties(seed: int) -> None:
    kw = dict(length=20.0, bounds=BOUNDS, corridor=0.3, margin=0.2, turn_deg=(30.0, 120.0))
    p = random_polyline_track(np.random.default_rng(seed), **kw)
    q = random_polyline_track(np.random.default_rng(seed), **kw)
    assert np.array_equal(p.vertices, q.vertices)
    assert p.length == pytest.approx(20.0, abs=1e-9)
    assert all(s.kind == "line" for s in p.segments)
    turns = np.degrees(np.abs(np.diff([s.start_heading for s in p.segments])))
    turns = np.minimum(turns, 360 - turns)
    assert np.all((turns >= 30 - 1e-9) & (turns <= 120 + 1e-9))
    v = p.vertices
    inset = 0.5
    assert v[:, 0].min() >= BOUNDS[0] + inset - 1e-9 and v[:, 0].max() <= BOUNDS[2] - inset + 1e-9
    assert v[:, 1].min() >= BOUNDS[1] + inset - 1e-9 and v[:, 1].max() <= BOUNDS[3] - inset + 1e-9
    legs = np.hypot(*np.diff(v, axis=0).T)
    assert np.all(legs >= 1.5 - 1e-9)
    # Non-adjacent legs keep the clearance (4 * corridor).
    for i in range(len(p.segments)):
        for j in range(i + 2, len(p.segments)):
            a = p.segments[i].point_at(np.linspace(0, p.segments[i].length, 300))
            b = p.segments[j].point_at(np.linspace(0, p.segments[j].length, 300))
            d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1]).min()
            assert d >= 1.2 - 0.02


def test_long_tracks_fit() -> None:
    for seed in range(3):
        assert random_track(np.random.default_rng(seed), length=50.0).length == pytest.approx(50)
        p = random_polyline_track(np.random.default_rng(seed), length=50.0)
        assert p.length == pytest.approx(50)


def test_bad_arguments() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="Generator"):
        random_track(0)
    with pytest.raises(ValueError, match="min_turn_radius must be > 0"):
        random_track(rng, min_turn_radius=0.0)
    with pytest.raises(ValueError, match="start"):
        random_track(rng, bounds=(1.0, 1.0, 5.0, 5.0))
    with pytest.raises(ValueError, match="no room"):
        random_track(rng, bounds=(-0.5, -0.5, 0.5, 0.5), corridor=0.6)
    with pytest.raises(ValueError, match="could not fit"):
        random_track(rng, length=500.0, bounds=(-3, -3, 3, 3), max_tries=300)
    with pytest.raises(ValueError, match="turn_deg"):
        random_polyline_track(rng, turn_deg=(120.0, 30.0))
    with pytest.raises(ValueError, match="corridor must be >= 0"):
        random_polyline_track(rng, corridor=-1.0)


def test_self_clearance_kernel_matches_the_numpy_expression():
    from mobrob_gym.paths.random_tracks import _nearest_far_sample

    rng = np.random.default_rng(3)
    for m, n in ((1, 1), (7, 40), (30, 300)):
        pts, old = rng.uniform(-3, 3, (m, 2)), rng.uniform(-3, 3, (n, 2))
        s_old = np.sort(rng.uniform(0, 10, n))
        s_new = 10.0 + np.sort(rng.uniform(0, 2, m))
        gap = 3.0
        keep = s_old < s_new[-1] - gap
        d = np.hypot(pts[:, None, 0] - old[None, keep, 0], pts[:, None, 1] - old[None, keep, 1])
        d[s_new[:, None] - s_old[None, keep] < gap] = np.inf
        want = d.min() if d.size else np.inf
        assert _nearest_far_sample(pts, s_new, old, s_old, gap) == want
    assert _nearest_far_sample(pts, s_new, old[:0], s_old[:0], gap) == np.inf


def test_turn_range_is_checked_before_the_unchecked_arcs():
    from mobrob_gym.paths import random_track

    for bad in ((0.0, 0.0), (200.0, 400.0), (90.0, 30.0)):
        with pytest.raises(ValueError, match="turn_deg"):
            random_track(np.random.default_rng(0), turn_deg=bad)

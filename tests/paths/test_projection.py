"""Projection against a brute-force dense-polyline projection: 10,000 points per track."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import TRACK_NAMES, Path, make_track, random_polyline_track, random_track

from .brute import brute_project

N_POINTS = 10_000
TOL = 1e-3  # [m]


def _points_near(path: Path, rng: np.random.Generator, n: int) -> np.ndarray:
    """Points along the track (lateral spread ~ corridor), around every vertex (corners)
    and around and beyond the two ends."""
    n_v, n_e = n // 5, n // 10
    n_a = n - n_v - 2 * n_e
    s = rng.uniform(0.0, path.length, n_a)
    along = path.point_at(s) + rng.normal(0.0, 0.6, (n_a, 2))
    verts = path.vertices[rng.integers(0, len(path.vertices), n_v)] + rng.normal(0, 0.3, (n_v, 2))
    ends = [path.point_at(e) + rng.normal(0.0, 0.5, (n_e, 2)) for e in (0.0, path.length)]
    return np.concatenate([along, verts, *ends])


def _check(path: Path, pts: np.ndarray, rng: np.random.Generator) -> None:
    s, off, head = path.project(pts)
    s_bf, d_bf, side_bf = brute_project(path, pts)
    # Distance: as close as the brute force's (itself within 0.1 mm of exact), to 1 mm.
    assert np.max(np.abs(np.abs(off) - d_bf)) < TOL
    # The reported s is where that distance is attained, and the heading is the one at s.
    q = path.point_at(s)
    assert np.allclose(np.hypot(*(q - pts).T), np.abs(off), atol=1e-9)
    assert np.allclose(np.cos(head - path.heading_at(s)), 1.0, atol=1e-12)
    # Side: agrees with the brute force wherever the answer is unambiguous (same nearest
    # point, not at a sharp corner, not on the line).
    near_v = np.min(np.abs(s_bf[:, None] - path.vertex_s[None, :]), axis=1) < 0.05
    same = (
        np.abs(np.remainder(s - s_bf + 0.5 * path.length, path.length) - 0.5 * path.length) < 0.01
        if path.closed
        else np.abs(s - s_bf) < 0.01
    )
    clear = same & ~near_v & (d_bf > 0.01)
    assert clear.mean() > 0.5
    assert np.all(np.sign(off[clear]) == side_bf[clear])
    # Single-point hot path with a hint within 0.5 m of the true s: same answer.
    idx = rng.choice(len(pts), 500, replace=False)
    for i in idx:
        hint = float(s_bf[i] + rng.uniform(-0.5, 0.5))
        if not path.closed:
            hint = min(max(hint, 0.0), path.length)
        s1, off1, _h1 = path.project(pts[i], s_hint=hint)
        assert abs(abs(off1) - d_bf[i]) < TOL
        q1 = path.point_at(s1)
        assert math.hypot(q1[0] - pts[i, 0], q1[1] - pts[i, 1]) == pytest.approx(
            abs(off1), abs=1e-9
        )


@pytest.mark.parametrize("name", TRACK_NAMES)
def test_named_tracks_against_brute_force(name: str) -> None:
    rng = np.random.default_rng(TRACK_NAMES.index(name))
    path = make_track(name)
    _check(path, _points_near(path, rng, N_POINTS), rng)


def test_scaled_track_against_brute_force() -> None:
    rng = np.random.default_rng(11)
    path = make_track("slalom", scale=0.5)  # tighter curvature
    _check(path, _points_near(path, rng, N_POINTS // 2), rng)


@pytest.mark.parametrize("seed", [0, 1])
def test_random_tracks_against_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for path in (random_track(rng, length=25.0), random_polyline_track(rng, length=25.0)):
        _check(path, _points_near(path, rng, N_POINTS // 2), rng)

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


def test_a_drawn_arc_is_tested_as_the_arc_segment_it_becomes():
    """random_track tests a drawn arc through _ArcCandidate and builds the ArcSegment only
    when the arc is accepted: length, bounding box and sample points must be the segment's,
    bit for bit, or the track would change; so must a line's samples (_line_points)."""
    from mobrob_gym.paths.random_tracks import _ArcCandidate, _line_points, _LineCandidate
    from mobrob_gym.paths.segments import ArcSegment, LineSegment

    rng = np.random.default_rng(3)
    for _ in range(400):
        x, y = rng.uniform(-8.0, 8.0, 2)
        h = rng.uniform(-math.pi, math.pi)
        radius = rng.uniform(0.3, 4.0)
        sweep = rng.uniform(1e-3, 2.0 * math.pi) * rng.choice((-1.0, 1.0))
        args = (float(x), float(y), float(h), float(radius), float(sweep))
        cand, arc = _ArcCandidate(*args), ArcSegment.trusted_from_start(*args)
        assert cand.length == arc.length
        assert cand.bbox() == arc.bbox()
        m = int(rng.integers(1, 40))
        u = arc.length * np.arange(1, m + 1) / m
        assert np.array_equal(cand.point_at(u), arc.point_at(u))
        assert np.array_equal(cand.point_at(u[-1:] + 1.0), arc.point_at(u[-1:] + 1.0))  # clipped
        line = LineSegment((x, y), (x + radius * math.cos(h), y + radius * math.sin(h)))
        v = line.length * np.arange(1, m + 1) / m
        assert np.array_equal(_line_points(line, v), line.point_at(v))
        assert np.array_equal(_line_points(line, v + 1.0), line.point_at(v + 1.0))
        # a drawn line is tested through _LineCandidate, the LineSegment built when accepted
        end = (float(x) + radius * math.cos(h), float(y) + radius * math.sin(h))
        cand_line = _LineCandidate(float(x), float(y), *end)
        assert (cand_line.length, cand_line.tx, cand_line.ty) == (line.length, line.tx, line.ty)
        assert cand_line.bbox() == line.bbox()
        assert np.array_equal(_line_points(cand_line, v), line.point_at(v))
        built = cand_line.segment()
        assert built.start.tolist() == line.start.tolist()
        assert built.end.tolist() == line.end.tolist()
    with pytest.raises(ValueError, match="LineSegment"):  # LineSegment's refusal, kept
        _LineCandidate(1.0, 2.0, 1.0, 2.0)


def test_turn_range_is_checked_before_the_unchecked_arcs():
    from mobrob_gym.paths import random_track

    for bad in ((0.0, 0.0), (200.0, 400.0), (90.0, 30.0)):
        with pytest.raises(ValueError, match="turn_deg"):
            random_track(np.random.default_rng(0), turn_deg=bad)


# ---------------------------------------------------------------- the training track mix

from pathlib import Path as _FsPath  # noqa: E402

import yaml  # noqa: E402

from mobrob_gym.paths import make_track, path_from_spec  # noqa: E402
from mobrob_gym.paths.track_mix import (  # noqa: E402
    TRACK_MIX_KINDS,
    random_figure_eight,
    random_kind_track,
    random_mixed_track,
)

MIX_BOUNDS = (-6.0, -6.0, 6.0, 6.0)
# the v1 vehicles' min_turn_radius [m] (0.4385 tricycles, 0.5219 ackermann) times a margin,
# and a larger radius
MIX_RADII = (0.4385, 0.5219 * 1.1, 1.2)


def _crossings(path, ds: float = 0.02) -> int:
    """Proper intersections between non-neighbouring chords of the sampled centre line."""
    _, pts = path.sample(ds)
    if path.closed:
        pts = np.vstack([pts, pts[:1]])
    a, b = pts[:-1], pts[1:]

    def orient(p, q, r):
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1])
                       - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))  # fmt: skip

    A, B = a[:, None], b[:, None]
    C, D = a[None, :], b[None, :]
    hit = (orient(A, B, C) * orient(A, B, D) < 0) & (orient(C, D, A) * orient(C, D, B) < 0)
    n = len(a)
    i, j = np.triu_indices(n, k=2)
    far = (j - i) % n > 1 if path.closed else np.ones_like(i, dtype=bool)
    far &= ~((i == 0) & (j == n - 1)) if path.closed else far
    return int(hit[i[far], j[far]].sum())


def _max_curvature(path) -> float:
    s = np.linspace(0.0, path.length, 4001)
    return float(np.abs(path.curvature_at(s)).max())


@pytest.mark.parametrize("radius", MIX_RADII)
@pytest.mark.parametrize("seed", range(4))
def test_figure_eight_crosses_itself(seed: int, radius: float) -> None:
    p = random_figure_eight(np.random.default_rng(seed), min_turn_radius=radius, bounds=MIX_BOUNDS)
    assert p.closed
    assert _crossings(p) >= 1  # the two legs cross (once, at the chain's start)
    assert _max_curvature(p) <= 1.0 / radius + 1e-9
    x0, y0, x1, y1 = p.bounds
    assert x0 >= MIX_BOUNDS[0] - 1e-9 and x1 <= MIX_BOUNDS[2] + 1e-9
    assert y0 >= MIX_BOUNDS[1] - 1e-9 and y1 <= MIX_BOUNDS[3] + 1e-9


def test_crossing_counter_on_named_tracks() -> None:
    assert _crossings(make_track("figure_eight")) == 1
    assert _crossings(make_track("circle")) == 0 and _crossings(make_track("s_curve")) == 0


def test_smooth_kinds_do_not_cross() -> None:
    # the crossing count tells the kinds apart: a checker that finds crossings everywhere fails
    for kind in ("smooth", "tight"):
        p = random_kind_track(kind, np.random.default_rng(3), min_turn_radius=0.6,
                              bounds=MIX_BOUNDS, length=10.0, self_clearance=2.2)  # fmt: skip
        assert _crossings(p) == 0


@pytest.mark.parametrize("kind", sorted(TRACK_MIX_KINDS))
@pytest.mark.parametrize("radius", MIX_RADII)
def test_mix_kinds_curvature_and_determinism(kind: str, radius: float) -> None:
    kw = dict(min_turn_radius=radius, bounds=MIX_BOUNDS, corridor=0.5, length=10.0,
              margin=0.5, self_clearance=2.2)  # fmt: skip
    for seed in range(3):
        p = random_kind_track(kind, np.random.default_rng(seed), **kw)
        assert p.name == f"random_{kind}"
        assert _max_curvature(p) <= 1.0 / radius + 1e-9  # never tighter than the vehicle
        assert p.to_spec() == random_kind_track(kind, np.random.default_rng(seed), **kw).to_spec()
        other = random_kind_track(kind, np.random.default_rng(seed + 50), **kw)
        assert other.to_spec() != p.to_spec()
        assert path_from_spec(p.to_spec()).length == pytest.approx(p.length, abs=1e-9)


def test_corners_kind_is_filleted_for_steered_and_sharp_for_spot_turners() -> None:
    kw = dict(bounds=MIX_BOUNDS, length=10.0, self_clearance=2.2)
    steered = random_kind_track("corners", np.random.default_rng(1), min_turn_radius=0.6, **kw)
    arcs = [s for s in steered.segments if s.kind == "arc"]
    assert arcs and all(s.radius == pytest.approx(0.6) for s in arcs)
    sharp = random_kind_track("corners", np.random.default_rng(1), min_turn_radius=0.6,
                              sharp_corners=True, **kw)  # fmt: skip
    assert all(s.kind == "line" for s in sharp.segments) and len(sharp.segments) >= 2


def test_mixed_track_draws_every_weighted_kind_only() -> None:
    kw = dict(min_turn_radius=0.6, bounds=MIX_BOUNDS, length=10.0, self_clearance=2.2)
    names = {random_mixed_track(np.random.default_rng(s), {"tight": 1, "figure_eight": 2},
                                **kw).name for s in range(20)}  # fmt: skip
    assert names == {"random_tight", "random_figure_eight"}
    with pytest.raises(ValueError, match="unknown kind 'figure8'"):
        random_mixed_track(np.random.default_rng(0), {"figure8": 1}, **kw)
    with pytest.raises(ValueError, match="positive sum"):
        random_mixed_track(np.random.default_rng(0), {"tight": 0}, **kw)


def _suite_tracks() -> list:
    root = _FsPath(__file__).resolve().parents[2] / "configs" / "benchmark"
    out = []
    for file in sorted(root.glob("*.yaml")):
        for t in yaml.safe_load(file.read_text()).get("tracks", []):
            out.append(make_track(t) if isinstance(t, str) else path_from_spec(t))
    return out


def _in_start_frame(path, n: int = 400) -> np.ndarray:
    """``n`` points evenly along ``path`` in its start frame (start at 0, heading +x)."""
    pts = path.point_at(np.linspace(0.0, path.length, n)) - path.point_at(0.0)
    h = path.heading_at(0.0)
    c, s = math.cos(h), math.sin(h)
    return pts @ np.array([[c, -s], [s, c]])


def test_no_suite_track_is_produced() -> None:
    suite = _suite_tracks()
    assert any(p.closed for p in suite) and len(suite) >= 8  # figure_eight, circle, ... read
    shapes = [(p.length, _in_start_frame(p)) for p in suite]
    mirror = np.array([1.0, -1.0])
    fig8 = make_track("figure_eight")  # the comparison finds a suite track when it is one
    assert any(abs(n - fig8.length) < 1e-9 and np.abs(_in_start_frame(fig8) - r).max() < 1e-9
               for n, r in shapes)  # fmt: skip
    for kind in TRACK_MIX_KINDS:
        for seed in range(10):
            p = random_kind_track(kind, np.random.default_rng(seed), min_turn_radius=0.6,
                                  bounds=MIX_BOUNDS, length=10.0, self_clearance=2.2)  # fmt: skip
            mine = _in_start_frame(p)
            for length, ref in shapes:
                if abs(length - p.length) > 0.2:
                    continue  # a different length: a different track
                gap = min(np.abs(mine - ref).max(), np.abs(mine * mirror - ref).max())
                assert gap > 0.2, f"{kind} seed {seed} reproduces a suite track"

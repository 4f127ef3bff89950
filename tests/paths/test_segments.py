"""Lines and arcs: lengths, curvature, frames, exact windowed projection, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import ArcSegment, LineSegment


@pytest.mark.parametrize("radius", [0.3, 1.0, 2.5])
@pytest.mark.parametrize("sweep", [0.1, math.pi / 2, -2.0, 2 * math.pi, -5.5])
def test_arc_length_curvature_and_end_points(radius: float, sweep: float) -> None:
    arc = ArcSegment((1.0, -2.0), radius, 0.3, sweep)
    assert arc.length == pytest.approx(radius * abs(sweep), abs=1e-9)
    u = np.linspace(0.0, arc.length, 101)
    assert np.allclose(arc.curvature_at(u), math.copysign(1.0 / radius, sweep), atol=1e-9)
    pts = arc.point_at(u)
    assert np.allclose(np.hypot(*(pts - arc.center).T), radius, atol=1e-12)
    # Chord length between samples matches the arc length (to second order in the step).
    chord = np.hypot(*np.diff(pts, axis=0).T)
    step = arc.length / 100
    assert np.allclose(chord, 2 * radius * np.sin(step / (2 * radius)), atol=1e-12)
    # Heading is the tangent: perpendicular to the radius, turning with the sweep's sign.
    h = arc.heading_at(u)
    radial = (pts - arc.center) / radius
    assert np.allclose(np.cos(h) * radial[:, 0] + np.sin(h) * radial[:, 1], 0.0, atol=1e-12)
    assert np.allclose(
        radial[:, 0] * np.sin(h) - radial[:, 1] * np.cos(h), math.copysign(1.0, sweep), atol=1e-12
    )


def test_arc_from_start_pose() -> None:
    arc = ArcSegment.from_start((0.0, 0.0), 0.0, 2.0, math.pi / 2)
    assert np.allclose(arc.center, [0.0, 2.0])
    assert np.allclose(arc.end, [2.0, 2.0], atol=1e-12)
    assert arc.end_heading == pytest.approx(math.pi / 2)
    right = ArcSegment.from_start((0.0, 0.0), 0.0, 1.0, -math.pi)
    assert np.allclose(right.center, [0.0, -1.0])
    assert np.allclose(right.end, [0.0, -2.0], atol=1e-12)


def test_line_geometry() -> None:
    line = LineSegment((1.0, 1.0), (4.0, 5.0))
    assert line.length == pytest.approx(5.0)
    assert np.allclose(line.point_at([0.0, 2.5, 5.0]), [[1, 1], [2.5, 3], [4, 5]])
    assert np.allclose(line.heading_at([0.0, 5.0]), math.atan2(4, 3))
    assert np.allclose(line.curvature_at([1.0]), 0.0)
    assert line.bbox() == (1.0, 1.0, 4.0, 5.0)


def _dense_min(seg, pts: np.ndarray, lo: float, hi: float) -> np.ndarray:
    u = np.linspace(lo, hi, 200_001)
    q = seg.point_at(u)
    d2 = (q[None, :, 0] - pts[:, None, 0]) ** 2 + (q[None, :, 1] - pts[:, None, 1]) ** 2
    return d2.min(axis=1)


@pytest.mark.parametrize("window", [(0.0, None), (0.5, 2.0), (2.9, 3.0)])
def test_scalar_projection_exact_within_window(window: tuple[float, float | None]) -> None:
    rng = np.random.default_rng(3)
    arc = ArcSegment((0.0, 0.0), 1.5, -1.0, 2.5)
    line = LineSegment((-1.0, 0.5), (2.0, -1.0))
    pts = rng.uniform(-2.5, 2.5, (40, 2))
    for seg in (arc, line):
        lo = window[0]
        hi = seg.length if window[1] is None else min(window[1], seg.length)
        ref = _dense_min(seg, pts, lo, hi)
        for p, r in zip(pts, ref, strict=True):
            u, d2 = seg.project_scalar(float(p[0]), float(p[1]), lo, hi)
            assert lo <= u <= hi
            assert d2 <= r + 1e-12  # never worse than the dense minimum ...
            assert d2 >= r - 1e-6  # ... and the dense minimum is within (1e-5 m)^2-ish of it
            q = seg.point_at(u)
            assert float(np.sum((q - p) ** 2)) == pytest.approx(d2, abs=1e-12)


def test_arc_bbox_includes_axis_extremes() -> None:
    arc = ArcSegment((0.0, 0.0), 1.0, -0.5, math.pi)  # passes through angle 0 and pi/2
    x0, y0, x1, y1 = arc.bbox()
    dense = arc.point_at(np.linspace(0, arc.length, 100_001))
    assert x1 == pytest.approx(1.0) and y1 == pytest.approx(1.0)
    assert x0 == pytest.approx(dense[:, 0].min(), abs=1e-9)
    assert y0 == pytest.approx(dense[:, 1].min(), abs=1e-9)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: LineSegment((0, 0), (0, 0)), "length"),
        (lambda: LineSegment((0, float("nan")), (1, 0)), "start"),
        (lambda: LineSegment((0,), (1, 0)), "pair"),
        (lambda: ArcSegment((0, 0), -1.0, 0.0, 1.0), "radius"),
        (lambda: ArcSegment((0, 0), 1.0, 0.0, 0.0), "sweep"),
        (lambda: ArcSegment((0, 0), 1.0, 0.0, 7.0), "sweep"),
        (lambda: ArcSegment((0, 0), 1.0, float("inf"), 1.0), "start_angle"),
    ],
)
def test_bad_segments(make, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make()


def test_trusted_from_start_is_from_start_bit_for_bit():
    """The random-track generator's unchecked constructor builds the very same arc."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        x, y, h = rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4)
        radius = rng.uniform(0.1, 5.0)
        sweep = rng.uniform(0.01, 2 * math.pi) * rng.choice([-1.0, 1.0])
        a = ArcSegment.from_start((x, y), h, radius, sweep)
        b = ArcSegment.trusted_from_start(x, y, h, radius, sweep)
        for name in ArcSegment.__slots__:
            va, vb = getattr(a, name), getattr(b, name)
            assert np.array_equal(va, vb) and np.asarray(va).dtype == np.asarray(vb).dtype, name
        assert not b.end.flags.writeable

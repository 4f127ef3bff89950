"""Range scanner: analytic ranges, numpy vs pymunk ray casting, noise, dropout, config."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.paths import make_track
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig, beam_angles_for, cast_rays
from mobrob_gym.world.maps import corridor_map

ROOM = np.array([[-2, -2, 2, -2], [2, -2, 2, 2], [2, 2, -2, 2], [-2, 2, -2, -2]], float)


def _beam(scanner: RangeScanner, angle: float) -> int:
    return int(np.argmin(np.abs(np.angle(np.exp(1j * (scanner.beam_angles - angle))))))


@pytest.mark.parametrize("backend", ["compiled", "numpy", "pymunk"])
def test_square_room_analytic_ranges(backend):
    cfg = RangeScannerConfig(n_beams=16, max_range=4.0, range_std=0.0, backend=backend)
    sc = RangeScanner(cfg, ROOM)
    r = sc.scan(np.zeros(3), np.random.default_rng(0))
    assert r[_beam(sc, 0.0)] == pytest.approx(2.0, abs=1e-12)
    assert r[_beam(sc, math.pi / 4)] == pytest.approx(2 * math.sqrt(2), abs=1e-12)
    assert r[_beam(sc, -math.pi / 2)] == pytest.approx(2.0, abs=1e-12)
    # every beam: distance to the square's edge along its direction
    a = sc.beam_angles
    expected = 2.0 / np.maximum(np.abs(np.cos(a)), np.abs(np.sin(a)))
    np.testing.assert_allclose(r, expected, atol=1e-12)
    # off-centre and turned by 90 deg: beam 0 looks along +y
    r2 = sc.scan_true((0.5, -1.0, math.pi / 2))
    assert r2[_beam(sc, 0.0)] == pytest.approx(3.0, abs=1e-12)
    assert r2[_beam(sc, math.pi / 2)] == pytest.approx(2.5, abs=1e-12)  # looks along -x
    np.testing.assert_allclose(sc.scan_exact(np.zeros((1, 3)))[0], expected, atol=1e-12)


def test_max_range_when_nothing_is_hit():
    for walls in (np.zeros((0, 4)), ROOM * 10.0):
        for backend in ("compiled", "numpy", "pymunk"):
            sc = RangeScanner(RangeScannerConfig(max_range=4.0, backend=backend), walls)
            assert np.all(sc.scan(np.array([0.3, 0.1, 1.0]), np.random.default_rng(0)) == 4.0)
        assert np.all(
            cast_rays(np.zeros((5, 3)), beam_angles_for(16, 2 * np.pi), walls, 4.0) == 4.0
        )
    # no hit reads max_range exactly, whatever its value (no 1 / (1 / r) rounding)
    for top in (3.7, 49.0, 0.1 + 0.2, 7.3):
        for backend in ("compiled", "numpy", "pymunk"):
            sc = RangeScanner(RangeScannerConfig(max_range=top, backend=backend), ROOM * 100)
            assert np.all(sc.scan_true(np.zeros(3)) == top)
            assert np.all(sc.scan(np.zeros(3), np.random.default_rng(0)) == top)
        assert np.all(sc.scan_exact(np.zeros((3, 3))) == top)
    # a room corner farther than max_range: the diagonal beams read max_range
    sc = RangeScanner(RangeScannerConfig(max_range=2.5, range_std=0.0), ROOM)
    r = sc.scan_true(np.zeros(3))
    assert r[_beam(sc, math.pi / 4)] == 2.5 and r[_beam(sc, 0.0)] == pytest.approx(2.0)


@pytest.mark.parametrize("n_beams", [8, 16, 33])
def test_the_three_backends_agree_on_a_corridor_map(n_beams):
    m = corridor_map(make_track("figure_eight"), 1.0)
    rng = np.random.default_rng(1)
    poses = np.column_stack((m.free_space_sample(rng, 200), rng.uniform(-np.pi, np.pi, 200)))
    a = RangeScanner(RangeScannerConfig(n_beams=n_beams, backend="numpy"), m)
    b = RangeScanner(RangeScannerConfig(n_beams=n_beams, backend="pymunk"), m)
    c = RangeScanner(RangeScannerConfig(n_beams=n_beams, backend="compiled"), m)
    ra = np.array([a.scan_true(p) for p in poses])
    rb = np.array([b.scan_true(p) for p in poses])
    rc = np.array([c.scan_true(p) for p in poses])
    np.testing.assert_allclose(ra, rb, atol=1e-9)
    np.testing.assert_allclose(rc, ra, atol=1e-9)
    np.testing.assert_allclose(a.scan_exact(poses), ra, atol=1e-9)
    assert (ra < a.max_range).mean() > 0.5  # the test is not all max-range readings
    assert ra.min() > 0.0


def test_cell_cache_matches_batch_far_from_origin():
    walls = ROOM + np.array([100.0, -50.0, 100.0, -50.0])
    sc = RangeScanner(RangeScannerConfig(n_beams=24, max_range=3.0), walls)
    rng = np.random.default_rng(2)
    poses = np.column_stack(
        (rng.uniform(98.1, 101.9, 300), rng.uniform(-51.9, -48.1, 300), rng.uniform(-4, 4, 300))
    )
    np.testing.assert_allclose(
        np.array([sc.scan_true(p) for p in poses]), sc.scan_exact(poses), atol=1e-12
    )


def test_noise_statistics_match_the_config():
    std = 0.05
    sc = RangeScanner(RangeScannerConfig(n_beams=16, range_std=std, max_range=4.0), ROOM)
    rng = np.random.default_rng(3)
    scans = np.array([sc.scan(np.zeros(3), rng) for _ in range(3000)])
    err = scans - sc.scan_true(np.zeros(3))
    assert abs(err.mean()) < 4 * std / math.sqrt(err.size)
    assert err.std() == pytest.approx(std, rel=0.03)
    np.testing.assert_allclose(err.std(axis=0), std, rtol=0.1)  # per beam too
    assert scans.min() >= 0.0 and scans.max() <= 4.0


def test_dropout_reads_max_range_at_the_configured_rate():
    sc = RangeScanner(RangeScannerConfig(range_std=0.0, dropout_prob=0.2, max_range=4.0), ROOM)
    rng = np.random.default_rng(4)
    scans = np.array([sc.scan(np.zeros(3), rng) for _ in range(2000)])
    frac = (scans == 4.0).mean()
    assert frac == pytest.approx(0.2, abs=4 * math.sqrt(0.2 * 0.8 / scans.size))


def test_seeded_scans_repeat():
    sc = RangeScanner(RangeScannerConfig(range_std=0.1, dropout_prob=0.1), ROOM)
    a = [sc.scan((0.1, 0.2, 0.3), np.random.default_rng(7)) for _ in range(2)]
    assert np.array_equal(a[0], a[1])


def test_beam_angles_and_config_validation():
    np.testing.assert_allclose(
        beam_angles_for(4, 2 * math.pi), [-math.pi, -math.pi / 2, 0, math.pi / 2]
    )
    fov = math.radians(270)
    a = beam_angles_for(5, fov)
    np.testing.assert_allclose(a, np.linspace(-fov / 2, fov / 2, 5))
    assert beam_angles_for(1, 1.0).tolist() == [0.0]
    with pytest.raises(ValueError, match=r"scanner\.max_range must be > 0 \[m\]"):
        RangeScannerConfig(max_range=-1.0)
    with pytest.raises(ValueError, match=r"scanner\.n_beams"):
        RangeScannerConfig(n_beams=0)
    with pytest.raises(ValueError, match=r"scanner\.dropout_prob"):
        RangeScannerConfig(dropout_prob=1.5)
    with pytest.raises(ValueError, match="backend"):
        RangeScannerConfig(backend="box2d")
    with pytest.raises(ValueError, match=r"walls\[1\] is not finite"):
        RangeScanner(RangeScannerConfig(), np.array([[0, 0, 1, 0], [0, 0, np.nan, 1.0]]))


def test_add_range_noise_is_the_masked_clipped_numpy_expression() -> None:
    from mobrob_gym.sensors.scanner import add_range_noise

    rng = np.random.default_rng(3)
    r = np.concatenate([rng.uniform(0.0, 4.0, 200), [4.0, 5.0, 0.0, np.nan, 3.99999]])
    z = rng.standard_normal(r.size)
    noise = z * 0.05
    noise[r >= 4.0] = 0.0
    want = np.maximum(np.minimum(r + noise, 4.0), 0.0)
    got = r.copy()
    add_range_noise(got, z, 0.05, 4.0)
    assert np.array_equal(got, want, equal_nan=True)
    assert got[200] == 4.0 and got[201] == 4.0  # max range (and beyond) stays max range

"""Likelihood field (distance grid, log table) and the fast scan model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.localisation.likelihood_field import LikelihoodField
from mobrob_gym.localisation.scan_model import ScanLikelihood
from mobrob_gym.world.maps import Map


def test_distance_equals_exact_distance_within_resolution(room: Map) -> None:
    field = LikelihoodField(room.walls, room.bounds, max_range=6.0, resolution=0.05)
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-3, 13, 5000), rng.uniform(-3, 11, 5000)])
    cap = field.far_distance
    assert 1.0 < cap < 3.0  # [m] 8 sigma_hit or so
    exact = np.minimum(room.distance_to_walls(pts), cap)
    got = field.distance_at(pts)
    # the cell value is exact at the cell centre; a point is within res / sqrt(2) of it
    assert np.max(np.abs(got - exact)) <= 0.05 * math.sqrt(0.5) + 1e-9
    # at the cell centres it is exact (to round-off), wall junctions included
    cx = field.origin[0] + (np.arange(field.shape[1]) + 0.5) * field.resolution
    cy = field.origin[1] + (np.arange(field.shape[0]) + 0.5) * field.resolution
    gx, gy = np.meshgrid(cx[::7], cy[::7])
    centres = np.column_stack([gx.ravel(), gy.ravel()])
    err = np.abs(field.distance_at(centres) - np.minimum(room.distance_to_walls(centres), cap))
    assert err.max() < 1e-9


def test_corridor_map_distances_are_exact_at_every_cell_centre() -> None:
    """A random track's corridor map (about a hundred short walls meeting at junctions): the
    compiled stamping gives the exact capped distance at every cell centre of the grid."""
    from mobrob_gym.paths import random_track
    from mobrob_gym.world.maps import make_map

    rng = np.random.default_rng(5)
    path = random_track(rng, length=12.0, bounds=(-6, -6, 6, 6), corridor=0.4, margin=0.2)
    m = make_map("corridor", path, rng, wall_distance=0.6)
    assert m.walls.shape[0] > 40
    f = LikelihoodField(m.walls, m.bounds, max_range=4.0, resolution=0.05)
    cx = f.origin[0] + (np.arange(f.shape[1]) + 0.5) * f.resolution
    cy = f.origin[1] + (np.arange(f.shape[0]) + 0.5) * f.resolution
    gx, gy = np.meshgrid(cx, cy)
    exact = np.minimum(
        m.distance_to_walls(np.column_stack([gx.ravel(), gy.ravel()])), f.far_distance
    )
    assert np.max(np.abs(f.distance.ravel() - exact)) < 1e-12
    assert np.mean(exact < f.far_distance) > 0.1  # the walls' neighbourhood is on the grid


def test_capped_table_equals_the_uncapped_mixture(room: Map) -> None:
    """Beyond far_distance the table is the floor to float32 precision: capping changes no
    cell, so the table equals the mixture of the exact (uncapped) distances."""
    f = LikelihoodField(room.walls, room.bounds, max_range=6.0, resolution=0.1)
    cx = f.origin[0] + (np.arange(f.shape[1]) + 0.5) * f.resolution
    cy = f.origin[1] + (np.arange(f.shape[0]) + 0.5) * f.resolution
    gx, gy = np.meshgrid(cx, cy)
    d = room.distance_to_walls(np.column_stack([gx.ravel(), gy.ravel()]))
    assert d.max() > 2 * f.far_distance  # the margin reaches far beyond the cap
    want = f._log_likelihood(d).astype(np.float32)
    assert np.max(np.abs(f.distance.ravel() - np.minimum(d, f.far_distance))) < 1e-12
    # float32 table of float64 distances equal to round-off: equal but for the odd last bit
    assert np.max(np.abs(f.log_table - want)) <= 1e-6 * np.max(np.abs(want))
    assert np.mean(f.log_table == want) > 0.999


def test_field_key_and_cache_reuse(room: Map, scanner, diff_model) -> None:
    from mobrob_gym.localisation import (
        LikelihoodFieldConfig,
        MclConfig,
        MonteCarloLocaliser,
        likelihood_field_for,
    )

    cfg = MclConfig(n_particles=50)
    field = likelihood_field_for(room, scanner.max_range, cfg)
    cache: dict = {}
    rng = np.random.default_rng(0)
    a = MonteCarloLocaliser(diff_model, room, scanner, cfg, rng, cache=cache)
    b = MonteCarloLocaliser(diff_model, room, scanner, cfg, rng, cache=cache)
    assert a.field is b.field and a.field.key == field.key
    assert np.array_equal(a.field.log_table, field.log_table)
    c = MonteCarloLocaliser(diff_model, room, scanner, cfg, rng, field=field)
    assert c.field is field
    other = MclConfig(n_particles=50, scan=LikelihoodFieldConfig(sigma_hit=0.3))
    with pytest.raises(ValueError, match="prebuilt likelihood field"):
        MonteCarloLocaliser(diff_model, room, scanner, other, rng, field=field)


def test_log_table_is_the_robust_mixture(room: Map) -> None:
    f = LikelihoodField(
        room.walls, room.bounds, max_range=6.0, sigma_hit=0.2, z_hit=0.8, z_rand=0.2
    )
    d = f.distance.ravel()
    expected = np.log(
        0.8 * np.exp(-0.5 * (d / 0.2) ** 2) / (0.2 * math.sqrt(2 * math.pi)) + 0.2 / 6.0
    )
    assert np.allclose(f.log_table, expected, atol=1e-5)
    assert f.log_floor == pytest.approx(math.log(0.2 / 6.0))
    assert np.all(f.log_table >= f.log_floor - 1e-6)  # a far beam costs a bounded amount


def test_no_walls_gives_a_flat_table() -> None:
    f = LikelihoodField(np.zeros((0, 4)), (0, 0, 5, 5), max_range=4.0)
    assert np.all(np.isinf(f.distance))
    assert np.allclose(f.log_table, f.log_floor)


def test_bad_arguments_raise() -> None:
    with pytest.raises(ValueError, match="resolution"):
        LikelihoodField(np.zeros((0, 4)), (0, 0, 5, 5), max_range=4.0, resolution=0.0)
    with pytest.raises(ValueError, match="bounds"):
        LikelihoodField(np.zeros((0, 4)), (0, 0, -5, 5), max_range=4.0)
    with pytest.raises(ValueError, match="z_rand"):
        LikelihoodField(np.zeros((0, 4)), (0, 0, 5, 5), max_range=4.0, z_rand=0.0)


def _reference(field: LikelihoodField, particles, ranges, angles, max_range) -> np.ndarray:
    """Naive version: end points by trigonometry on (N, B), lookups, skip max-range beams."""
    ok = np.isfinite(ranges) & (ranges < max_range) & (ranges >= 0)
    r, a = ranges[ok], angles[ok]
    ex = particles[:, 0:1] + r * np.cos(particles[:, 2:3] + a)
    ey = particles[:, 1:2] + r * np.sin(particles[:, 2:3] + a)
    pts = np.column_stack([ex.ravel(), ey.ravel()])
    return field.log_likelihood_at(pts).reshape(len(particles), -1).sum(axis=1)


def test_scan_model_matches_the_naive_computation(room: Map, scanner) -> None:
    field = LikelihoodField(room.walls, room.bounds, max_range=scanner.max_range)
    model = ScanLikelihood(field, scanner.beam_angles, scanner.max_range, capacity=8)
    rng = np.random.default_rng(1)
    particles = np.column_stack(
        [rng.uniform(0.2, 9.8, 500), rng.uniform(0.2, 7.8, 500), rng.uniform(-4, 4, 500)]
    )
    ranges = scanner.scan(np.array([2.0, 3.0, 0.4]), rng)
    ranges[[1, 5]] = scanner.max_range  # no return
    ranges[7] = np.nan
    got = model(particles, ranges)
    assert model.n_used == np.count_nonzero(ranges < scanner.max_range) <= 13
    want = _reference(field, particles, ranges, scanner.beam_angles, scanner.max_range)
    # float32 arithmetic may move an end point across a cell border: allow rare differences
    close = np.abs(got - want) < 1e-3
    assert close.mean() > 0.98
    assert np.all(np.isfinite(got))


def test_scan_model_prefers_the_true_pose_and_subsamples(room: Map, scanner) -> None:
    field = LikelihoodField(room.walls, room.bounds, max_range=scanner.max_range)
    rng = np.random.default_rng(2)
    true = np.array([6.0, 3.0, 1.0])
    ranges = scanner.scan(true, rng)
    n_hits = np.count_nonzero(ranges < scanner.max_range)
    assert n_hits >= 10
    offsets = np.array([[0, 0, 0], [0.3, 0, 0], [0, -0.3, 0], [0, 0, 0.2], [2, 2, 2]])
    for max_beams in (0, 8):
        model = ScanLikelihood(field, scanner.beam_angles, scanner.max_range, max_beams)
        ll = model(true + offsets, ranges)
        assert np.argmax(ll) == 0
        assert model.n_used == (
            n_hits
            if max_beams == 0
            else np.count_nonzero(ranges[model.beam_subset] < scanner.max_range)
        )
        assert model.beam_subset.size == (16 if max_beams == 0 else 8)
    # all beams max-range: nothing to score, all zeros
    model = ScanLikelihood(field, scanner.beam_angles, scanner.max_range)
    assert np.all(model(true + offsets, np.full(16, scanner.max_range)) == 0.0)
    with pytest.raises(ValueError, match="shape"):
        model(true + offsets, np.ones(5))


def test_particles_far_off_the_map_are_safe(room: Map, scanner) -> None:
    field = LikelihoodField(room.walls, room.bounds, max_range=scanner.max_range)
    model = ScanLikelihood(field, scanner.beam_angles, scanner.max_range)
    far = np.array([[1e6, -1e6, 0.0], [-50.0, 3.0, 1.0], [5.0, 1e9, 0.0], [5.0, 4.0, 0.0]])
    ll = model(far, np.full(16, 2.0))
    assert ll.shape == (4,) and np.all(np.isfinite(ll))

"""MCL's compiled method paths against the numpy code they replace, float for float."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.localisation import MclConfig
from mobrob_gym.localisation.belief import summarise
from mobrob_gym.localisation.likelihood_field import likelihood_field_for
from mobrob_gym.localisation.mcl import MonteCarloLocaliser
from mobrob_gym.localisation.scan_model import ScanLikelihood, beam_skip_mask
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig


def _clouds(rng: np.random.Generator, n: int, modes: int) -> np.ndarray:
    """``modes`` clusters of particles over a 10 m x 8 m room, headings anywhere."""
    centres = rng.uniform((0.5, 0.5, -math.pi), (9.5, 7.5, math.pi), (modes, 3))
    pick = rng.integers(0, modes, n)
    p = centres[pick] + rng.normal(0.0, (0.3, 0.3, 0.4), (n, 3))
    p[:, 2] = (p[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return p


@pytest.mark.parametrize("seed", range(12))
def test_the_compiled_summary_is_belief_summarise(room, diff_model, seed: int) -> None:
    rng = np.random.default_rng(seed)
    loc = MonteCarloLocaliser(diff_model, room, None, MclConfig(), rng)
    cfg = loc.config
    n = int(rng.integers(5, 600))
    for modes in (1, 2, 3, 6):
        p = _clouds(rng, n, modes)
        w = rng.random(n) ** 4
        if seed % 3 == 0:
            w[rng.random(n) < 0.7] = 0.0  # many zero weights: the cluster may hold none
            w[0] = 1.0
        loc.load_belief(p, w)
        want_pose, want_cov, _ = summarise(
            loc.particles, loc.weights, loc._bounds(), cfg.cluster_radius, cfg.cluster_heading
        )
        pose, cov = loc._summary()
        assert np.array_equal(pose, want_pose), (modes, pose - want_pose)
        assert np.array_equal(cov, want_cov)


def _skip_reference(model, particles: np.ndarray, ranges: np.ndarray) -> tuple[np.ndarray, int]:
    """The numpy beam-skipped sum: ``per_beam``, ``beam_skip_mask``, numpy's row sum."""
    r = model.prepared(ranges)
    table, dist = model.per_beam(particles, r)
    used = beam_skip_mask(dist, *model.beam_skip)
    return table[:, used].sum(axis=1), int(used.sum())


@pytest.mark.parametrize("threshold", [0.3, 0.6, 0.95])
def test_the_compiled_beam_skip_is_the_numpy_one(room, threshold: float) -> None:
    rng = np.random.default_rng(int(threshold * 100))
    scanner = RangeScanner(RangeScannerConfig(n_beams=24, max_range=6.0), room)
    field = likelihood_field_for(room, 6.0, MclConfig())
    model = ScanLikelihood(field, scanner.beam_angles, 6.0, capacity=8,
                           beam_skip=(0.5, threshold, 0.9))  # fmt: skip
    skipped = 0
    for trial in range(40):
        n = int(rng.integers(1, 400))  # the buffer grows past its capacity
        truth = np.array([*rng.uniform((1.0, 1.0), (9.0, 7.0)), rng.uniform(-3.0, 3.0)])
        ranges = scanner.scan(truth, rng)
        ranges[rng.random(ranges.size) < 0.2] = 6.0  # dropouts: max range, no end point
        ranges[rng.random(ranges.size) < 0.2] *= rng.uniform(0.2, 0.9)  # unmapped objects
        p = truth + rng.normal(0.0, (0.3, 0.3, 0.2), (n, 3))
        if trial % 5 == 0:
            p[0] = (50.0, -40.0, 1.0)  # off the grid: clamped to a border cell
        want, n_used = _skip_reference(model, p, ranges)
        got = model(p, ranges).copy()
        assert np.array_equal(got, want)
        assert model.n_used == n_used
        skipped += model.n_skipped
    assert skipped > 0  # some beams were skipped, so the mask was exercised

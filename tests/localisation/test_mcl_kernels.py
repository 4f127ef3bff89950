"""The compiled MCL kernels against their numpy references."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import logsumexp

from mobrob_gym.localisation import mcl_kernels as K
from mobrob_gym.localisation.belief import weighted_pose_stats
from mobrob_gym.world.kinematics import _advance, advance_poses


def _particles(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack(
        [rng.normal(3.0, 0.5, n), rng.normal(-1.0, 0.2, n), rng.uniform(-math.pi, math.pi, n)]
    )


@pytest.mark.parametrize("n", [1, 7, 300])
def test_combine_normalise_is_logsumexp(n: int) -> None:
    rng = np.random.default_rng(n)
    prior = np.log(rng.dirichlet(np.ones(n)))
    ll = rng.normal(-40.0, 15.0, n)
    for beta in (1.0, 0.37):
        logw, w = np.empty(n), np.empty(n)
        log_total, ess = K.combine_normalise(prior, ll, beta, logw, w)
        x = prior + beta * ll
        want_total = logsumexp(x)
        assert log_total == pytest.approx(want_total, abs=1e-12)
        np.testing.assert_allclose(logw, x - want_total, atol=1e-12)
        np.testing.assert_allclose(w, np.exp(x - want_total), rtol=1e-12, atol=1e-300)
        assert ess == pytest.approx(1.0 / np.sum(w**2), rel=1e-12)


def test_combine_normalise_reports_no_finite_weight() -> None:
    prior = np.full(4, -np.inf)
    logw, w = np.empty(4), np.empty(4)
    assert K.combine_normalise(prior, np.zeros(4), 1.0, logw, w) == (-math.inf, 0.0)
    prior = np.array([0.0, np.nan, np.inf, 0.0])
    assert K.combine_normalise(prior, np.zeros(4), 1.0, logw, w)[0] == -math.inf


def test_pose_stats_match_the_numpy_formulas() -> None:
    rng = np.random.default_rng(4)
    p = _particles(rng, 500)
    p[:, 2] = (3.0 + rng.normal(0.0, 0.3, 500) + math.pi) % (2 * math.pi) - math.pi  # wraps
    w = rng.random(500)
    mean, cov = weighted_pose_stats(p, w)
    xy = (w @ p[:, :2]) / w.sum()
    heading = math.atan2(w @ np.sin(p[:, 2]), w @ np.cos(p[:, 2]))
    np.testing.assert_allclose(mean, [xy[0], xy[1], heading], atol=1e-12)
    dev = p - mean
    dev[:, 2] = (dev[:, 2] + math.pi) % (2 * math.pi) - math.pi
    want = (dev.T * w) @ dev / w.sum()
    np.testing.assert_allclose(cov, want, atol=1e-12)
    assert np.array_equal(cov, cov.T)
    assert abs(abs(mean[2]) - 3.0) < 0.1  # the circular mean, not the arithmetic one


@pytest.mark.parametrize("n", [1, 2, 5, 300, 1000])
def test_systematic_pick_is_searchsorted(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(20):
        w = rng.random(n) ** 6
        u = float(rng.random())
        idx = np.empty(n, dtype=np.int64)
        K.systematic_pick(w, u, idx)
        cum = np.cumsum(w / w.sum())
        cum[-1] = 1.0
        want = np.minimum(np.searchsorted(cum, (u + np.arange(n)) / n, side="right"), n - 1)
        assert np.array_equal(idx, want)
        counts = np.bincount(idx, minlength=n)
        expect = n * w / w.sum()
        assert np.all(counts >= np.floor(expect) - 1) and np.all(counts <= np.ceil(expect) + 1)


def test_advance_kernel_matches_the_broadcast_path() -> None:
    rng = np.random.default_rng(5)
    p = _particles(rng, 300)
    d_fwd, d_th = rng.normal(0.0, 0.05, 300), rng.normal(0.0, 0.5, 300)
    got = np.empty_like(p)
    advance_poses(p, d_fwd, d_th, got)
    assert np.array_equal(_advance(p, d_fwd, d_th), got)
    # the numpy path: one pose per row through the scalar branch
    want = np.array([_advance(p[i], d_fwd[i], d_th[i]) for i in range(300)])
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert np.all(np.abs(got[:, 2]) <= math.pi)

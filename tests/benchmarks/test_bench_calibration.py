"""The calibration benchmark's metrics on synthetic data with known answers."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repo root: `benchmarks`

from benchmarks.bench_calibration import (
    CHI2_95_2DOF,
    coverage,
    localiser_config,
    loss_events,
    mahalanobis2,
    motion_residuals,
    per_episode_table,
    rmse,
    summarise,
)


def test_coverage_of_a_known_gaussian_is_95_percent():
    rng = np.random.default_rng(0)
    n = 40_000
    a = rng.normal(size=(n, 2, 2)) * 0.1
    cov = a @ a.transpose(0, 2, 1) + 1e-4 * np.eye(2)  # a different covariance each step
    delta = np.einsum("nij,nj->ni", np.linalg.cholesky(cov), rng.normal(size=(n, 2)))
    assert coverage(delta, cov) == pytest.approx(0.95, abs=0.005)
    assert coverage(delta, cov / 4.0) < 0.6  # an overconfident belief covers far less
    assert coverage(delta, cov * 4.0) > 0.99


def test_mahalanobis_matches_the_inverse_and_handles_singular():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(10, 2, 2))
    cov = a @ a.transpose(0, 2, 1) + 0.1 * np.eye(2)
    d = rng.normal(size=(10, 2))
    want = np.einsum("ni,nij,nj->n", d, np.linalg.inv(cov), d)
    np.testing.assert_allclose(mahalanobis2(d, cov), want, rtol=1e-12)
    zero = np.zeros((2, 2, 2))
    np.testing.assert_array_equal(mahalanobis2(np.array([[0.0, 0.0], [0.1, 0.0]]), zero),
                                  [0.0, np.inf])  # fmt: skip
    assert CHI2_95_2DOF == pytest.approx(-2.0 * np.log(0.05), abs=1e-3)


def test_loss_events_count_crossings_and_rmse():
    e = np.array([0.1, 0.6, 0.7, 0.2, 0.6, 0.1])
    assert loss_events(e) == 2
    assert loss_events(np.array([0.9, 0.1])) == 1
    assert loss_events(np.zeros(0)) == 0
    assert rmse(np.array([3.0, 4.0])) == pytest.approx(np.sqrt(12.5))


def test_localiser_specs():
    cfg = localiser_config("mcl:nocompass", "realistic")
    assert cfg["name"] == "mcl" and cfg["mcl"]["sensors"]["use_compass"] is False
    assert cfg["use_gyro"] is True
    assert localiser_config("odometry:nogyro", "realistic")["use_gyro"] is False
    assert localiser_config("ekf", None) == {"name": "ekf"}
    with pytest.raises(ValueError, match="flag"):
        localiser_config("mcl:fast", None)


def test_summarise_pools_the_episodes():
    n = 100
    true = np.zeros((n, 3))
    est = np.zeros((n, 3))
    est[:, 0] = 0.1  # 0.1 m off along x on every step
    cov = np.broadcast_to(np.diag([0.01, 0.01, 0.01]), (n, 3, 3)).copy()  # std 0.1 m
    ep = {"t": np.arange(n) * 0.05, "true": true, "est": est, "cov": cov,
          "cross_track": np.full(n, 0.03), "success": True, "person": False}  # fmt: skip
    other = {**ep, "cross_track": np.full(n, 0.04), "success": False, "person": True}
    row = summarise([ep, other], 0.05)
    assert row["rmse"] == pytest.approx(0.1) and row["coverage"] == 1.0  # m2 = 1 <= 5.991
    assert row["cross_track_rms"] == pytest.approx(np.sqrt((0.03**2 + 0.04**2) / 2))
    assert row["success"] == 0.5 and row["person_collisions"] == 0.5
    assert row["hours"] == pytest.approx(2 * n * 0.05 / 3600)
    assert np.isnan(row["coverage_scan"])  # no step brought a scan
    assert row["sd_ratio"] == pytest.approx(1.0)  # std 0.1 m for an error of 0.1 m


def test_per_episode_figures_make_up_the_pooled_coverage():
    """One episode inside its ellipse on every step, one outside on every step (std 0.01 m for
    a 0.1 m error) and twice as long: pooled 1/3, per episode 1 and 0, each with its own
    RMSE, track and seed; the table lists both."""
    n = 50
    inside = {"t": np.arange(n) * 0.05, "true": np.zeros((n, 3)), "est": np.zeros((n, 3)),
              "cov": np.broadcast_to(np.eye(3) * 0.01, (n, 3, 3)).copy(),
              "cross_track": np.zeros(n), "success": True,
              "track": "slalom", "seed": 3}  # fmt: skip
    est = np.zeros((2 * n, 3))
    est[:, 0] = 0.1
    outside = {**inside, "t": np.arange(2 * n) * 0.05, "true": np.zeros((2 * n, 3)), "est": est,
               "cov": np.broadcast_to(np.eye(3) * 1e-4, (2 * n, 3, 3)).copy(),
               "cross_track": np.zeros(2 * n), "success": False, "seed": 4}  # fmt: skip
    row = summarise([inside, outside], 0.05)
    assert row["coverage"] == pytest.approx(1 / 3)
    first, second = row["per_episode"]
    assert (first["coverage"], first["rmse"], first["steps"]) == (1.0, 0.0, n)
    assert second["coverage"] == 0.0 and second["rmse"] == pytest.approx(0.1)
    assert (second["track"], second["seed"], second["success"]) == ("slalom", 4, False)
    text = per_episode_table([{"localiser": "mcl", **row}])
    assert "| mcl | slalom | 3 | 50 | 0.000 | 1.000 | True |" in text
    assert "| mcl | slalom | 4 | 100 | 0.100 | 0.000 | False |" in text


def test_scan_step_coverage_leaves_out_the_inflated_steps():
    """Every fourth step brings a scan and a belief 10x too sure (std 0.01 m for a 0.1 m
    error); the other steps an ellipse inflated 100x (std 10 m), as unweighted injected
    particles make it: the pooled coverage says 0.75, the scan steps 0, and the median std is
    far above the error."""
    n = 100
    scan = np.arange(n) % 4 == 0
    std = np.where(scan, 0.01, 10.0)
    cov = np.zeros((n, 3, 3))
    cov[:, 0, 0] = cov[:, 1, 1] = cov[:, 2, 2] = std**2
    est = np.zeros((n, 3))
    est[:, 1] = 0.1
    ep = {"t": np.arange(n) * 0.05, "true": np.zeros((n, 3)), "est": est, "cov": cov,
          "cross_track": np.zeros(n), "success": True, "person": False, "scan": scan}  # fmt: skip
    row = summarise([ep], 0.05)
    assert row["coverage"] == pytest.approx(0.75)
    assert row["coverage_scan"] == 0.0
    assert row["sd_ratio"] == pytest.approx(100.0)


def test_motion_residuals_of_known_motions():
    rng = np.random.default_rng(2)
    n = 500
    fwd = rng.uniform(0.01, 0.04, n)
    turn = rng.normal(0.0, 0.03, n)

    def episode(true_step):
        poses = [np.zeros(3)]
        for f, w in zip(fwd, turn, strict=True):
            poses.append(true_step(poses[-1], f, w))
        poses = np.array(poses)
        return {"start": poses[0], "true": poses[1:], "forward": fwd, "turn": turn}

    def model(p, f, w):  # the odometry equations: turn, then along the new heading
        th = p[2] + w
        return np.array([p[0] + f * np.cos(th), p[1] + f * np.sin(th), th])

    def arc(p, f, w):  # a chord at the mid heading, the wheels 1 % short
        th = p[2] + w / 2
        return np.array([p[0] + 0.99 * f * np.cos(th), p[1] + 0.99 * f * np.sin(th), p[2] + w])

    exact = motion_residuals([episode(model)])
    assert abs(exact["lateral_turn"]) < 1e-9 and exact["lateral_slip"] < 1e-9
    assert exact["forward_rel"] < 1e-9 and exact["turn_std"] < 1e-12
    m = motion_residuals([episode(arc)])
    assert m["lateral_turn"] == pytest.approx(-0.5 * 0.99, rel=1e-3)
    assert m["forward_bias"] == pytest.approx(-0.01, abs=1e-3)
    assert exact["forward_bias_rms"] < 1e-9


def test_per_episode_scale_error():
    """Two episodes whose wheels read 2 % and 4 % long (the truth moves 1/1.02 and 1/1.04 of
    the encoders' travel): the pooled bias is their travel-weighted mean, the per-episode RMS
    and maximum are the episodes' own."""
    fwd = np.full(200, 0.02)
    turn = np.zeros(200)

    def episode(scale):
        x = np.concatenate([[0.0], np.cumsum(fwd * scale)])
        poses = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
        return {"start": poses[0], "true": poses[1:], "forward": fwd, "turn": turn}

    m = motion_residuals([episode(1 / 1.02), episode(1 / 1.04)])
    b1, b2 = 1 / 1.02 - 1, 1 / 1.04 - 1
    assert m["forward_bias"] == pytest.approx((b1 + b2) / 2, rel=1e-9)
    assert m["forward_bias_rms"] == pytest.approx(np.sqrt((b1**2 + b2**2) / 2), rel=1e-9)
    assert m["forward_bias_max"] == pytest.approx(abs(b2), rel=1e-9)


def test_the_v1_ekf_belief_is_not_wildly_overconfident():
    """Two seeded v1 episodes, the PID follower on the EKF's estimate: the squared Mahalanobis
    distance of the position error under the reported covariance (2 dof) has expectation 2 for
    a calibrated belief. Its mean over the ~700 steps may miss 2 by a good deal (successive
    steps are strongly correlated, so only a few dozen are independent, and the error is
    partly a bias), hence the wide band [0.3, 5]: outside it the belief is 2.5x too sure or
    several times too wide. Without the sideways motion noise (``ekf.lateral`` zero, the v0
    predict) the same runs average about 10 and cover about 60 % of steps: it fails here."""
    from benchmarks.bench_calibration import run_episode

    m2 = []
    for track, seed in (("hairpin", 1), ("slalom", 0)):
        ep = run_episode("mobrob_gym/PathFollow-v1",
                         {"localiser": {"name": "ekf"}, "track": track}, seed)  # fmt: skip
        assert len(ep["t"]) > 200  # whole episodes, not a crash at the start
        m2.append(mahalanobis2(ep["est"][:, :2] - ep["true"][:, :2], ep["cov"][:, :2, :2]))
    m2 = np.concatenate(m2)
    assert 0.3 < float(np.mean(m2)) < 5.0
    assert float(np.mean(m2 <= CHI2_95_2DOF)) > 0.8

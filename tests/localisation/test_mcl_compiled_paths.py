"""MCL's compiled method paths against the numpy code they replace, float for float."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from mobrob_gym.localisation import MclConfig
from mobrob_gym.localisation.base import Localiser
from mobrob_gym.localisation.belief import summarise
from mobrob_gym.localisation.gyro_odometry import encoder_forward, encoder_motion
from mobrob_gym.localisation.likelihood_field import likelihood_field_for
from mobrob_gym.localisation.mcl import MonteCarloLocaliser
from mobrob_gym.localisation.scan_model import ScanLikelihood, beam_skip_mask
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig, SensorReadings
from mobrob_gym.world.kinematics import AckermannOdometry, DiffDriveOdometry, TricycleOdometry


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


def _methods_step(loc: MonteCarloLocaliser, u: np.ndarray, readings) -> object:
    """``Localiser.step``: the three methods, as the filter ran them before its compiled
    no-measurement path."""
    return Localiser.step(loc, u, readings)


def _state(loc: MonteCarloLocaliser) -> tuple:
    e = loc.estimate()
    return (loc.particles.tobytes(), loc.weights.tobytes(), loc.ess, e.pose.tobytes(),
            e.cov.tobytes(), e.ess_fraction, e.valid, loc.n_resamples, loc.last_injected,
            loc.total_injected, str(loc.rng.bit_generator.state))  # fmt: skip


@pytest.mark.parametrize("use_gyro", [False, True])
@pytest.mark.parametrize("kind", ["differential", "tricycle", "ackermann"])
def test_the_step_between_scans_is_the_three_methods_bit_for_bit(
    room, scanner, use_gyro: bool, kind: str
) -> None:
    model = {"differential": DiffDriveOdometry(0.3), "tricycle": TricycleOdometry(0.4),
             "ackermann": AckermannOdometry(0.4)}[kind]  # fmt: skip
    base = MclConfig()
    cfg = MclConfig(scan=dataclasses.replace(base.scan, beam_skip=use_gyro),
                    sensors=dataclasses.replace(base.sensors, use_compass=False))  # fmt: skip
    rng = np.random.default_rng(7)
    loc = MonteCarloLocaliser(model, room, scanner, cfg, np.random.default_rng(1),
                              use_gyro=use_gyro)  # fmt: skip
    loc.reset(np.array([2.0, 2.0, 0.3]), np.array([0.1, 0.1, 0.05]))
    truth = np.array([2.0, 2.0, 0.3])
    fast_steps = injected = 0
    for k in range(120):
        u = np.abs(rng.normal(0.02, 0.005, model.n_increments))
        if kind != "differential":
            u[-1] = rng.uniform(-0.3, 0.3)
        truth = model.propagate(truth, u)
        gyro = 0.2 + rng.normal(0.0, 0.01)
        if k % 6 == 0:  # a scan (weights change, the ESS drops, resampling comes due)
            ranges = scanner.scan(truth + np.array([0.3, 0.0, 0.0]), rng)  # a biased scan: low ESS
            readings = SensorReadings(ranges, None, None, gyro, None, 0.0)
        else:
            readings = SensorReadings(None, None, None, gyro, None, 0.0)
        readings.dt = 0.1
        if k == 60:  # a wide, multimodal belief: the cluster branch of the summary
            loc.load_belief(_clouds(rng, 300, 3), rng.random(300))
        ref = copy.deepcopy(loc)
        est = loc.step(u, readings)
        if readings.ranges is None:
            want = _methods_step(ref, u, readings)
        else:  # a scan step: the same (fused or methods) path on both
            want = ref.step(u, readings)
        assert np.array_equal(est.pose, want.pose) and np.array_equal(est.cov, want.cov)
        assert _state(loc) == _state(ref)
        fast_steps += readings.ranges is None
        injected += loc.last_injected
    assert fast_steps > 90 and loc.n_resamples > 3 and injected > 0


MODELS = [DiffDriveOdometry(0.3), TricycleOdometry(0.4), TricycleOdometry(0.4, rear_steered=True),
          AckermannOdometry(0.4)]  # fmt: skip


@pytest.mark.parametrize("model", MODELS)
def test_the_compiled_encoder_forward_is_encoder_motion(model) -> None:
    rng = np.random.default_rng(11)
    k = model.n_increments
    for _ in range(3000):
        u = rng.normal(0.0, 0.05, k)
        if not isinstance(model, DiffDriveOdometry):
            u[-1] = rng.uniform(-1.0, 1.0)  # a steering angle [rad]
        assert encoder_forward(u, *model.compiled_motion()) == encoder_motion(model, u)[0]

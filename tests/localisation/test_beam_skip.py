"""MCL's beam skipping (AMCL's ``do_beamskip``): beams that most particles disagree with, the
ones an unmapped object blocks, are left out."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.config import from_mapping
from mobrob_gym.localisation import LocaliserConfig, make_localiser
from mobrob_gym.localisation.scan_model import beam_skip_mask, converged
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig, SensorReadings
from mobrob_gym.world.maps import Map


def test_mask_keeps_agreed_beams_and_falls_back_to_all():
    near, far = 0.1, 2.0
    dist = np.array([[near, far, near, far], [near, far, far, far], [near, near, near, far]])
    # beam 0: 3/3 near, beam 1: 1/3, beam 2: 2/3, beam 3: 0/3
    np.testing.assert_array_equal(beam_skip_mask(dist, 0.5, 0.4, 0.9), [True, False, True, False])
    # skipping 3 of 4 beams (>= 0.75) is taken as a lost belief: all beams are used
    np.testing.assert_array_equal(beam_skip_mask(dist, 0.5, 0.7, 0.75), [True] * 4)


def _run(room, diff_model, beam_skip: bool, seed: int) -> float:
    """Drive along the room past an unmapped wall 0.45 m to the robot's left, which the map
    does not have; the mean position error over the drive [m]."""
    obstacle = np.array([[1.0, 1.45, 8.0, 1.45]])
    world = Map(np.vstack([room.walls, obstacle]), room.landmarks, room.bounds)
    scan_cfg = RangeScannerConfig(n_beams=16, max_range=6.0, range_std=0.02)
    world_scanner = RangeScanner(scan_cfg, world)
    map_scanner = RangeScanner(scan_cfg, room)
    cfg = {"mcl": {"scan": {"beam_skip": beam_skip}, "augmented": False}}
    loc = make_localiser("mcl", diff_model, room, map_scanner, cfg, np.random.default_rng(seed))
    rng = np.random.default_rng(100 + seed)
    true = np.array([1.5, 1.0, 0.0])
    loc.reset(true, np.array([0.05, 0.05, 0.02]))
    errors = []
    u = np.array([0.04, 0.04])
    for _ in range(100):
        true = diff_model.propagate(true, u)
        loc.predict(u * 1.03 + rng.normal(0.0, 0.002, 2))
        loc.update(SensorReadings(world_scanner.scan(true, rng), None, None, None, None, 0.0))
        errors.append(float(np.hypot(*(loc.estimate().pose[:2] - true[:2]))))
    return float(np.mean(errors))


def test_skipping_keeps_the_estimate_closer_beside_an_unmapped_wall(room, diff_model):
    plain = [_run(room, diff_model, False, s) for s in range(3)]
    skip = [_run(room, diff_model, True, s) for s in range(3)]
    assert all(a < b for a, b in zip(skip, plain, strict=True)), (plain, skip)
    assert np.mean(skip) < 0.8 * np.mean(plain), (plain, skip)


def test_beam_skip_config_is_validated():
    with pytest.raises(ValueError, match="beam_skip_threshold"):
        from_mapping(LocaliserConfig, {"mcl": {"scan": {"beam_skip_threshold": 1.5}}})


def test_converged_is_amcls_test_with_room_for_outliers():
    rng = np.random.default_rng(0)
    tight = np.column_stack([rng.normal(2.0, 0.1, (200, 2)), rng.normal(0, 0.1, 200)])
    assert converged(tight, 0.5)
    spread = tight.copy()
    spread[:10, :2] += 3.0  # 5 % of the particles elsewhere
    assert not converged(spread, 0.5)  # AMCL: every particle near the middle
    assert converged(spread, 0.5, fraction=0.9)
    assert not converged(spread, 0.5, fraction=0.99)
    assert converged(spread, 0.0)  # distance 0: skip whatever the belief
    with pytest.raises(ValueError, match="beam_skip_converged_fraction"):
        from_mapping(LocaliserConfig, {"mcl": {"scan": {"beam_skip_converged_fraction": 2.0}}})
    with pytest.raises(ValueError, match="n_global"):
        from_mapping(LocaliserConfig, {"mcl": {"n_global": -1}})


def _converged_numpy(particles, distance, fraction=1.0):
    """The numpy expression the compiled test replaced (its reference)."""
    if distance <= 0.0:
        return True
    xy = particles[:, :2]
    inside = np.all(np.abs(xy - np.median(xy, axis=0)) <= distance, axis=1)
    return bool(np.count_nonzero(inside) >= fraction * xy.shape[0])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's median of a column with NaN
def test_compiled_convergence_test_decides_as_the_numpy_one():
    """Odd and even counts, ties, particles on the distance's edge, a NaN, strided input:
    the same verdict as the numpy reference on every set, and both verdicts occur."""
    from mobrob_gym.localisation.mcl_kernels import converged_count

    rng = np.random.default_rng(4)
    verdicts = set()
    for trial in range(400):
        n = int(rng.integers(1, 400))
        p = rng.normal(rng.uniform(-5, 5), rng.uniform(0.01, 1.0), (n, 3))
        if trial % 5 == 0:  # ties and points exactly on the edge of the box
            p[:, :2] = np.round(p[:, :2], 1)
        if trial % 37 == 0:
            p[rng.integers(n), int(rng.integers(2))] = np.nan
        distance, fraction = float(rng.uniform(0.05, 1.5)), float(rng.uniform(0.5, 1.0))
        want = _converged_numpy(p, distance, fraction)
        assert converged(p, distance, fraction) == want, trial
        verdicts.add(want)
        if trial % 7 == 0:  # a strided view is copied, not misread
            wide = np.hstack([p, p])[:, ::2]
            assert converged(wide, distance, fraction) == _converged_numpy(wide, distance, fraction)
    assert verdicts == {True, False}
    med = np.median(p[:, :2], axis=0)
    inside = np.all(np.abs(p[:, :2] - med) <= 0.3, axis=1).sum()
    assert converged_count(p, 0.3) == inside  # the count itself


def _localiser(room, diff_model, scan_cfg, **mcl):
    cfg = {"mcl": {"scan": {"beam_skip": True}, "augmented": False, **mcl}}
    return make_localiser("mcl", diff_model, room, RangeScanner(scan_cfg, room), cfg,
                          np.random.default_rng(3))  # fmt: skip


def test_beams_are_skipped_only_once_the_particles_have_converged(room, diff_model):
    """AMCL's rule: a global start (particles over the whole room) uses every beam; a tight
    tracking cloud skips the beams most particles disagree with (a wall the map lacks)."""
    obstacle = np.array([[1.0, 1.45, 8.0, 1.45]])
    world = Map(np.vstack([room.walls, obstacle]), room.landmarks, room.bounds)
    scan_cfg = RangeScannerConfig(n_beams=16, max_range=6.0, range_std=0.02)
    true = np.array([1.5, 1.0, 0.0])
    ranges = RangeScanner(scan_cfg, world).scan(true, np.random.default_rng(1))
    readings = SensorReadings(ranges, None, None, None, None, 0.0)
    tracking = _localiser(room, diff_model, scan_cfg)
    tracking.reset(true, np.array([0.05, 0.05, 0.02]))
    tracking.update(readings)
    assert tracking._scan.skipping and tracking._scan.n_skipped > 0
    spread = _localiser(room, diff_model, scan_cfg, n_global=500)
    spread.reset(mode="global")
    assert spread.n_particles == 500  # n_global particles for a global start
    spread.update(readings)
    assert not spread._scan.skipping and spread._scan.n_skipped == 0
    always = _localiser(
        room, diff_model, scan_cfg, scan={"beam_skip": True, "beam_skip_converged_distance": 0.0}
    )
    always.reset(mode="global")
    always.update(readings)
    assert always._scan.skipping

"""MCL's ``resample_with_measurement``: resampling and injection wait for a step that weighs."""

from __future__ import annotations

import numpy as np
import pytest

from mobrob_gym.localisation import make_localiser
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig, SensorReadings


def _filter(room, diff_model, hold: bool):
    scan_cfg = RangeScannerConfig(n_beams=16, max_range=6.0, range_std=0.02)
    scanner = RangeScanner(scan_cfg, room)
    cfg = {"mcl": {"resample_with_measurement": hold, "alpha_fast": 0.5}}
    loc = make_localiser("mcl", diff_model, room, scanner, cfg, np.random.default_rng(4))
    loc.reset(np.array([1.5, 1.0, 0.0]), np.array([0.05, 0.05, 0.02]))
    return loc, scanner


def _readings(ranges):
    return SensorReadings(ranges, None, None, None, None, 0.0)


@pytest.mark.parametrize("hold", [False, True])
def test_no_resampling_or_injection_between_scans_when_held(room, diff_model, hold):
    loc, scanner = _filter(room, diff_model, hold)
    rng = np.random.default_rng(0)
    u = np.array([0.02, 0.02])
    good = scanner.scan(np.array([1.5, 1.0, 0.0]), rng)
    loc.step(u, _readings(good))
    # a scan taken 1 m away: the likelihood drops, so augmented MCL wants to inject
    loc.step(u, _readings(scanner.scan(np.array([2.5, 1.6, 0.5]), rng)))
    assert loc.injection_probability() > 0.05
    n0, injected0 = loc.n_resamples, loc.total_injected
    std0 = np.sqrt(np.diag(loc.estimate().cov)[:2])
    for _ in range(3):  # steps without a scan
        est = loc.step(u, _readings(None))
    std = np.sqrt(np.diag(est.cov)[:2])
    if hold:
        assert (loc.n_resamples, loc.total_injected) == (n0, injected0)
        assert np.all(std < 2.0 * std0 + 0.05)  # no unweighted random particles reported
    else:
        assert loc.total_injected > injected0 and loc.n_resamples > n0
    # the next scan step resamples (and injects) in both
    loc.step(u, _readings(good))
    assert loc.total_injected > injected0 and loc.n_resamples > n0
    with pytest.raises(ValueError, match="resample_with_measurement"):
        bad = {"mcl": {"resample_with_measurement": 1}}
        make_localiser("mcl", diff_model, room, scanner, bad, np.random.default_rng(0))

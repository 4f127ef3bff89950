"""A global start seeds augmented MCL's long-term average ``w_slow`` with the fit of a localised
robot (``MclConfig.global_fit_fraction``, ``scan_model.explained_fit``): a belief that
converges on a wrong pose then fits worse than that, and random particles are injected until
the true pose wins. Tracking starts are not touched."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.config import from_mapping
from mobrob_gym.localisation import LocaliserConfig, MclConfig, make_localiser
from mobrob_gym.localisation.likelihood_field import likelihood_field_for
from mobrob_gym.localisation.realism import localiser_realism
from mobrob_gym.localisation.scan_model import explained_fit
from mobrob_gym.sensors import SensorReadings

TRUE = np.array([2.0, 2.0, 0.3])  # where the robot stands [m, m, rad]


def _mcl(room, scanner, model, fraction: float, seed: int = 0):
    cfg = LocaliserConfig(mcl=MclConfig(n_particles=300, global_fit_fraction=fraction))
    return make_localiser("mcl", model, room, scanner, cfg, np.random.default_rng(seed))


def _scan(scanner, rng) -> SensorReadings:
    return SensorReadings(scanner.scan(TRUE, rng), None, None, None, None, 0.0)


def test_explained_fit_runs_from_the_fields_floor_to_its_peak(room, scanner) -> None:
    """``explained_fit`` is the likelihood field's own table: all beams on a wall is the
    table's best cell, none is its floor, and a fraction mixes the two per beam."""
    cfg = from_mapping(MclConfig, {"scan": {"z_hit": 0.5, "z_rand": 0.5, "beam_exponent": 0.4}})
    field = likelihood_field_for(room, scanner.config.max_range, cfg)
    s = cfg.scan
    fit = [explained_fit(f, s.z_hit, s.z_rand, s.sigma_hit, 6.0, s.beam_exponent)
           for f in (0.0, 0.5, 1.0)]  # fmt: skip
    # cells centred within half a cell of a wall (the Gaussian is flat there) and the cap
    assert fit[2] == pytest.approx(float(field.log_table.max()), abs=1e-3)
    assert fit[0] == pytest.approx(float(field.log_table.min()), abs=1e-3)
    assert fit[1] == pytest.approx(0.5 * (fit[0] + fit[2]))
    assert fit[2] == pytest.approx(0.4 * math.log(0.5 / (0.2 * math.sqrt(2 * math.pi)) + 0.5 / 6))


def test_a_global_start_seeds_w_slow_and_a_tracking_start_does_not(
    room, scanner, diff_model
) -> None:
    s = MclConfig().scan
    seed_fit = explained_fit(0.95, s.z_hit, s.z_rand, s.sigma_hit, 6.0, s.beam_exponent)
    seeded = _mcl(room, scanner, diff_model, 0.95)
    seeded.reset(None, None, mode="global")
    assert seeded._log_slow == seed_fit and seeded._log_fast is None
    assert seeded.injection_probability() == 0.0  # nothing averaged yet
    seeded.update(_scan(scanner, np.random.default_rng(1)))
    # w_fast is the first scan's average over the spread particles, far below the seed: the
    # next resampling injects (the first average would have made it 0)
    assert seeded._log_slow == seed_fit
    assert seeded._log_fast < seed_fit - 0.5
    assert seeded.injection_probability() > 0.3
    plain = _mcl(room, scanner, diff_model, 0.0)
    plain.reset(None, None, mode="global")
    plain.update(_scan(scanner, np.random.default_rng(1)))
    assert plain._log_slow == plain._log_fast == seeded._log_fast
    assert plain.injection_probability() == 0.0
    # a tracking start after a global one: both averages start from its first scan again
    seeded.reset(TRUE, np.array([0.05, 0.05, 0.02]))
    assert seeded._log_slow is None and seeded._log_fast is None
    seeded.update(_scan(scanner, np.random.default_rng(2)))
    assert seeded._log_slow == seeded._log_fast
    assert seeded.injection_probability() == 0.0


def test_v1_global_starts_that_converged_in_the_wrong_room_now_recover() -> None:
    """The v1 world (people, clutter, map error), rooms map: seeds on which the preset's MCL
    converged on a wrong pose within seconds and stayed there (w_slow seeded by the spread
    particles; benchmarks/bench_localisation.py --v1 before the seed) localise within 30 s
    with it."""
    from benchmarks.bench_localisation import V1, V1_ENV_ID, measure_global

    def localised(fraction: float) -> list[bool]:
        res = measure_global("rooms", (4, 8, 13), V1, mcl={"global_fit_fraction": fraction},
                             env_id=V1_ENV_ID)  # fmt: skip
        return [r["t_converge"] is not None for r in res["runs"]]

    assert localised(0.95) == [True, True, True]
    assert sum(localised(0.0)) <= 1  # 0 of 3 when the seed was introduced


def test_the_seed_leaves_a_tracking_run_bit_for_bit(drive) -> None:
    """Tracking starts (and a kidnap, which the filter is not told of) never read the seed."""
    kidnap = (60, (7.0, 5.0, math.pi))
    a = drive(mcl=MclConfig(global_fit_fraction=0.95), steps=120, kidnap=kidnap)
    b = drive(mcl=MclConfig(), steps=120, kidnap=kidnap)
    np.testing.assert_array_equal(a.errors, b.errors)
    np.testing.assert_array_equal(a.localiser.particles, b.localiser.particles)
    np.testing.assert_array_equal(a.localiser.weights, b.localiser.weights)


def test_global_fit_fraction_is_validated_and_set_only_in_the_v1_presets() -> None:
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match="global_fit_fraction"):
            from_mapping(LocaliserConfig, {"mcl": {"global_fit_fraction": bad}})
    assert MclConfig().global_fit_fraction == 0.0  # v0: w_slow from the first scan
    for vehicle in ("differential", "ackermann", "tricycle_front", "tricycle_rear"):
        assert localiser_realism("realistic", vehicle)["mcl"]["global_fit_fraction"] == 0.95
        assert "mcl" not in localiser_realism("ideal", vehicle)

"""Localiser parameter sets for the worlds' realism levels: ``ideal``, ``realistic``, ``harsh``.

``LOCALISER_REALISM[level]`` is a nested mapping of
:class:`~mobrob_gym.localisation.config.LocaliserConfig` fields to override (``ideal``
overrides nothing: the v0 localisers). It holds what a robot in that world would run: the gyro
in the prediction, the noise models that keep the reported uncertainty honest there, the
sources each filter fuses. The env's realism presets (``realism=`` in the env kwargs) compose
it with the sensor and world parameter sets.

What a realistic indoor robot runs (the sensors of ``mobrob_gym.sensors.realism``):

- every localiser predicts with the gyro (``use_gyro``): the encoders give the travel, the
  MEMS gyro the turn, as indoor robots fuse them (``gyro_odometry.py``);
- MCL is AMCL as a PR2 runs it: the likelihood-field mixture ``z_hit = z_rand = 0.5``,
  ``sigma_hit = 0.2`` m (ROS amcl ``amcl_diff.launch`` / Nav2 defaults; v0 keeps its
  0.9 / 0.1), beam skipping on (the guard against people and unmapped clutter), no compass
  (indoors its bias varies over the map; "compass on" keeps a std that covers that bias, and
  still hurts: the bias is correlated in space, see docs/localisation_results.md), no beacons
  (AMCL fuses none);
- the EKF fuses anonymous range-bearing landmarks (retro-reflectors) with gated
  nearest-neighbour association; no GPS (indoors), no compass;
- the noise models (``motion_noise``, the EKF's beacon model) are tuned with
  ``benchmarks/bench_calibration.py`` so that the reported 95 % ellipse holds the truth on
  about 90-98 % of steps; where that was not reached, docs/localisation_results.md says so.
  The filter's beacon model is wider than the sensor's noise (0.03 m, 0.5 deg) on purpose:
  it covers the linearisation and the odometry errors between sightings.

``harsh`` is the same robot with the wider beacon model its noisier reflectors need; its
noise models are not separately tuned.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

__all__ = ["LOCALISER_REALISM", "LOCALISER_VEHICLE_REALISM", "localiser_realism"]

_REALISTIC: dict[str, Any] = {
    "use_gyro": True,
    "odometry": {
        # tuned (bench_calibration, realistic sensors): a_rel 0.02 / gyro_rel 0.05 covered
        # 58 % of steps, a_rel 0.03 / gyro_rel 0.15 100 %
        "motion_noise": {"a_rel": 0.025, "a_abs": 0.001, "gyro_abs": 0.001, "gyro_rel": 0.1},
    },
    "ekf": {
        # the odometry's noise model (the same encoders and gyro) ...
        "motion_noise": {"a_rel": 0.03, "a_abs": 0.001, "gyro_abs": 0.001, "gyro_rel": 0.1},
        # ... and the sideways terms its increments cannot express, measured on the v1 floor
        # (bench_calibration --motion; docs/localisation_results.md, "v1 calibration"): the
        # robot moves 0.78 |forward dtheta| across the model's new heading in turns (an arc
        # chord's 0.5, the rest tyre skid) and slips 0.85 % of its travel sideways besides.
        # As white noise they are set wider (1.0, 1.75 %: the real errors keep their sign
        # through a turn, so they add up faster than independent draws); these put the
        # truth in the 95 % ellipse on 0.93-0.97 of steps on all four v1 vehicles
        "lateral": {"a_turn": 1.0, "a_rel": 0.0175},
        "sensors": {
            "use_compass": False,
            "use_gps": False,  # indoors; the `open` map is not treated as outdoors
            "use_beacons": True,
            "beacon_range_std": 0.1,  # [m] the sensor's 0.03 m, widened (see above)
            "beacon_bearing_std": 0.03,  # [rad] the sensor's 0.0087 rad, widened
        },
    },
    "mcl": {
        # tuned on the realistic sensors without people, clutter and map error: a_rel 0.06 /
        # gyro_abs 0.0015 covered 100 % of steps (too wide), these 96 %; kept for v1, where a
        # wider motion noise alone barely helps (a_rel 0.08: coverage 0.87)
        "motion_noise": {"a_rel": 0.05, "a_abs": 0.002, "gyro_abs": 0.0012, "gyro_rel": 0.05},
        # a global start with 1000 particles (AMCL's global start uses max_particles, 2000 in
        # Nav2; tracking keeps n_particles): on rooms with people, no compass, 20 seeds, global
        # localisation within 30 s: 65 % at 300 particles, 85 % at 1000, 80 % at 1500
        # (bench_localisation --v1 --seeds 20, with beam skipping only once converged)
        "n_global": 1000,
        # a global start seeds augmented MCL's long-term average with the fit of a scan 95 %
        # of whose beams end on a mapped wall (-0.049 per beam with the scan model below),
        # about what a tracking start seeds it with (the first scan at the known pose: median
        # -0.036 over rooms seeds 0-19). Seeded by the first scan of the spread particles
        # (-0.4 to -0.9), a belief converged in the wrong room fitted better than that and
        # augmented MCL never injected again: global localisation within 30 s on rooms with
        # people 12/20 -> 20/20 (seeds 0-19), 8/20 -> 20/20 (20-39), 20/20 (40-59);
        # bench_localisation --v1 (docs/localisation_results.md, the global part at the end)
        "global_fit_fraction": 0.95,
        # after a global start, a quarter of each injection re-spread about the belief
        # (std 0.2 m, 0.05 rad; injection.py) instead of over the map: the winning cloud had
        # collapsed 0.1-0.25 m off the truth and stayed there 10-20 s, its 95 % ellipse
        # holding the truth on 0.645 of the steps after convergence (RMSE 0.083 m); with it
        # 0.991 (0.038 m), as the same runs started at the known pose (0.986, 0.031 m).
        # Global localisation within 30 s 20/20 (seeds 0-19; share 0.5: 19/20, 1.0: 14/20,
        # too few particles left over the map to leave a wrong room). Tracking starts and
        # kidnaps never re-spread (bench_localisation --v1; docs/localisation_results.md)
        "global_respread": 0.25,
        # a tracking filter that injects at least 30 % of its particles at one resampling
        # (augmented MCL after a kidnapping; tracking injected at most 19 % at a time on the
        # four v1 ids, 48 episodes probed before the people fix) counts itself lost and
        # re-spreads as after a global start until the next reset. Tuned beside the preset
        # (seeds 0-19; 0.2-0.4 gave 17-20/20 kidnappings recovered within 30 s). As the
        # preset (bench_localisation --v1, seeds 0-19 / 20-59): 17/20 and 37/40 recovered,
        # median 3.6 / 4.3 s, the 95 % ellipse covering 0.96 / 0.98 of the steps after
        # recovery; without it, on the same runs, 18/20 and 36/40, 11.9 / 12.6 s, 0.69 / 0.60
        # (docs/localisation_results.md). On since 2026-12-18, with the v1 baselines, models
        # and leaderboards re-made on it
        "loss_respread": 0.3,
        # injection's draws in larger pools (the same distribution; augmented MCL injects on
        # most v1 steps, ~25 of 300 particles, so a 64-pose pool refilled every other step)
        "injection_pool": 1024,
        "slot_pool": 4096,
        # resample and inject only with a scan (AMCL's laser callback): else a step between
        # scans reports injected, unweighted particles in its covariance (the coverage of all
        # steps read 0.95 while the steps with a scan covered 0.59-0.76)
        "resample_with_measurement": True,
        # compass_std: the realistic compass's 0.2 rad RMS disturbance plus its 0.03 rad noise
        "sensors": {"use_compass": False, "compass_std": 0.25, "use_beacons": False},
        # beam_exponent: the 16 beams' errors are not independent in the v1 world (a wall
        # offset by the map error, a person or a piece of clutter moves several beams
        # together), so multiplying 16 likelihoods counts the same evidence several times and
        # the particle cloud shrinks below the error (Probabilistic Robotics, ch. 6: the
        # independence assumption; AMCL's answer is max_beams). Tempering each beam's
        # log-likelihood by 0.6 (about 10 independent beams' worth) took the v1 coverage from
        # 0.86 to 0.95 at RMSE 0.049 -> 0.052 m (bench_calibration; 0.5 gave 0.97). That is the
        # coverage pooled over all steps, which unweighted injected particles inflate on the
        # steps without a scan; on the steps with a scan the preset covers 0.59-0.76 on the
        # four v1 vehicles (docs/localisation_results.md, "v1 calibration, round 2": MCL's
        # injection needed fixing before this model could be calibrated on the honest figure).
        # With resampling only on scan steps (bench_calibration --seeds 3, 9 episodes each;
        # the Ackermann car and the tricycles with their a_rel below): 0.6 covered 0.75-0.89;
        # 0.4 (about 6 independent beams' worth) 0.90 (differential, Ackermann), 0.97 / 0.91
        # (tricycles front / rear) at RMSE 0.051-0.065 m; 0.3 0.91-0.98. Lower is also slower
        # to localise globally on rooms (bench_localisation --v1, 20 seeds: 85 / 60 / 45 % at
        # 0.6 / 0.4 / 0.3; kidnap recovery 90 / 90 / 70 %)
        "scan": {
            "z_hit": 0.5,
            "z_rand": 0.5,
            "sigma_hit": 0.2,
            "beam_skip": True,
            "beam_exponent": 0.4,
        },
    },
}

_HARSH = copy.deepcopy(_REALISTIC)
_HARSH["ekf"]["sensors"].update(beacon_range_std=0.15, beacon_bearing_std=0.05)
_HARSH["mcl"]["sensors"]["compass_std"] = 0.4  # [rad] the harsh 0.35 rad RMS + 0.05 noise

# Per-vehicle parts, merged over LOCALISER_REALISM[level] (localiser_realism). The tricycles'
# MCL gets a 6x wider distance-proportional term: their one driven wheel (the steered one)
# measures the travel, so its radius error and its slip are not averaged with a second
# wheel's. This project's own measurement (bench_calibration --motion, the oracle driving,
# v1, 30 episodes per vehicle; docs/localisation_results.md, "v1 calibration, round 2"): a
# per-episode odometry scale error of 0.96 % RMS against the differential's 0.75 %, a forward
# residual of 1.3-1.5 % per metre against 0.8 %. The size 0.3 is tuned on the coverage of the
# steps with a scan (0.59 -> 0.74-0.83 at seeds 0-1, RMSE 0.067-0.078 -> 0.062-0.064 m); a
# white per-step term must be far wider than the per-episode bias it stands in for.
_TRICYCLE_MCL = {"mcl": {"motion_noise": {"a_rel": 0.3}}}
# The Ackermann car: the same 0.3, tuned on the coverage alone (0.86 at a_rel 0.05, 0.88 at
# 0.15, 0.91 at 0.3; bench_calibration --seeds 3, resampling with a scan, beam_exponent 0.3):
# its rear wheels' mean over-reads the travel in the tight turns the car drives.

LOCALISER_VEHICLE_REALISM: dict[str, dict[str, dict[str, Any]]] = {
    "ideal": {},
    "realistic": {k: _TRICYCLE_MCL for k in ("tricycle_front", "tricycle_rear", "ackermann")},
    "harsh": {k: _TRICYCLE_MCL for k in ("tricycle_front", "tricycle_rear", "ackermann")},
}
"""Per realism level and vehicle kind, localiser overrides on top of :data:`LOCALISER_REALISM`
(a kind not listed: none); see :func:`localiser_realism`."""

LOCALISER_REALISM: dict[str, dict[str, Any]] = {
    "ideal": {},
    "realistic": _REALISTIC,
    "harsh": _HARSH,
}


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` merged in, nested mappings key by key (copies)."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def localiser_realism(level: str, vehicle: str = "differential") -> dict[str, Any]:
    """The localiser overrides of realism ``level`` for a robot of kind ``vehicle`` (a fresh
    copy): :data:`LOCALISER_REALISM` with the vehicle's entry of
    :data:`LOCALISER_VEHICLE_REALISM` merged in (``{}`` for ``ideal``, every vehicle)."""
    return deep_merge(LOCALISER_REALISM[level], LOCALISER_VEHICLE_REALISM[level].get(vehicle, {}))

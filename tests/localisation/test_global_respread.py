"""After a global start, a share of augmented MCL's injected particles is re-spread about the
belief (``MclConfig.global_respread``, ``injection.py``): a cloud collapsed onto a biased
cluster walks onto the truth and its reported covariance covers the error; tracking starts
never re-spread."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.config import from_mapping
from mobrob_gym.localisation import LocaliserConfig, MclConfig, make_localiser
from mobrob_gym.localisation.realism import localiser_realism
from mobrob_gym.sensors import SensorReadings

TRUE = np.array([2.0, 2.0, 0.3])  # where the robot stands [m, m, rad]
OFFSET = np.array([0.2, -0.12, 0.0])  # the collapsed cluster's bias [m, m, rad]
CHI2_95_2DOF = 5.991


def _mcl(room, scanner, model, share: float, seed: int = 0, n: int = 500, **mcl):
    """MCL with v1's scan model and motion noise, a global start of ``n`` particles, w_slow
    seeded by the 0.95 explained fit, and ``global_respread`` ``share``."""
    over = {"n_particles": 300, "n_global": n, "global_fit_fraction": 0.95,
            "global_respread": share, "motion_noise": {"a_rel": 0.05, "a_abs": 0.002},
            "scan": {"z_hit": 0.5, "z_rand": 0.5, "beam_exponent": 0.4}, **mcl}  # fmt: skip
    cfg = from_mapping(LocaliserConfig, {"mcl": over})
    return make_localiser("mcl", model, room, scanner, cfg, np.random.default_rng(seed))


def _collapsed(rng: np.random.Generator, n: int) -> np.ndarray:
    """A tight cloud (sd 2 cm, 0.01 rad) 0.23 m off the truth: what a global start's winner
    looks like on the v1 rooms benchmark (bench_localisation --v1)."""
    return TRUE + OFFSET + rng.standard_normal((n, 3)) * np.array([0.02, 0.02, 0.01])


def _stand(loc, scanner, rng: np.random.Generator, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Scan at the truth for ``steps`` steps (the robot stands): per step whether the truth
    lies in the reported 95 % ellipse, and the position error [m]."""
    inside, errors = [], []
    for k in range(steps):
        loc.predict(np.zeros(2))
        loc.update(SensorReadings(scanner.scan(TRUE, rng), None, None, None, None, 0.1 * k))
        e = loc.estimate()
        d = e.pose[:2] - TRUE[:2]
        inside.append(float(d @ np.linalg.solve(e.cov[:2, :2], d)) <= CHI2_95_2DOF)
        errors.append(math.hypot(*d))
    return np.array(inside), np.array(errors)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_biased_collapse_after_a_global_start_is_re_spread_and_covered(
    room, scanner, diff_model, seed
) -> None:
    """The cloud collapsed 0.23 m off the truth: without the re-spread it stays off (the
    truth outside its ellipse on every step, augmented MCL's map-wide particles never land
    near enough); with it the error falls to centimetres within 20 scans and the ellipse
    covers the truth on nearly every step."""
    runs = {}
    for share in (0.0, 0.5):
        loc = _mcl(room, scanner, diff_model, share, seed)
        loc.reset(None, None, mode="global")
        rng = np.random.default_rng(100 + seed)
        loc.load_belief(_collapsed(rng, 500))
        runs[share] = (*_stand(loc, scanner, rng, 40), loc.total_injected)
    inside, errors, injected = runs[0.0]
    assert injected > 0  # augmented MCL did inject, over the map
    assert errors[-10:].mean() > 0.1 and inside.mean() < 0.1
    inside, errors, injected = runs[0.5]
    assert errors[-10:].mean() < 0.05
    assert inside[20:].all() and inside.mean() >= 0.85


def test_a_tracking_start_never_re_spreads(room, scanner, diff_model) -> None:
    """The same collapsed cloud after a tracking start (the latch is off, also after a global
    start followed by a tracking one): every draw is the one without the re-spread, bit for
    bit."""
    out = []
    for share in (0.0, 1.0):
        loc = _mcl(room, scanner, diff_model, share)
        loc.reset(None, None, mode="global")
        loc.reset(TRUE, np.array([0.05, 0.05, 0.02]))  # back to tracking
        assert not loc._respreading
        rng = np.random.default_rng(7)
        loc.load_belief(_collapsed(rng, 300))
        loc._log_slow = -0.049  # a reference above the cluster's fit: augmented MCL injects
        _, errors = _stand(loc, scanner, rng, 25)
        out.append((errors, loc.particles.copy(), loc.weights.copy(), loc.total_injected))
    (e0, p0, w0, n0), (e1, p1, w1, n1) = out
    assert n0 == n1 > 0
    np.testing.assert_array_equal(e0, e1)
    np.testing.assert_array_equal(p0, p1)
    np.testing.assert_array_equal(w0, w1)


def test_re_spread_poses_are_drawn_from_the_weighted_particles(room, scanner, diff_model) -> None:
    """``_respread_poses``: each pose about a particle picked with probability its weight,
    with the configured std on x, y and heading (the heading wrapped)."""
    loc = _mcl(room, scanner, diff_model, 1.0, respread_xy=0.1, respread_heading=0.2)
    loc.reset(None, None, mode="global")
    a, b = np.array([2.0, 2.0, math.pi - 0.05]), np.array([7.0, 5.0, 0.0])
    loc.load_belief(np.array([a, b]), np.array([0.8, 0.2]))
    poses = loc._respread_poses(20_000)
    near_a = np.hypot(*(poses[:, :2] - a[:2]).T) < 1.0
    assert near_a.mean() == pytest.approx(0.8, abs=0.015)
    assert np.std(poses[near_a, 0]) == pytest.approx(0.1, rel=0.05)
    assert np.std(poses[~near_a, 1]) == pytest.approx(0.1, rel=0.05)
    assert np.all(np.abs(poses[:, 2]) <= math.pi)
    dth = (poses[near_a, 2] - a[2] + math.pi) % (2 * math.pi) - math.pi  # about pi: wraps
    assert np.std(dth) == pytest.approx(0.2, rel=0.05) and (poses[near_a, 2] < 0).any()


def test_injection_splits_between_the_belief_and_the_map(room, scanner, diff_model) -> None:
    """A global start's injection of k: round(share k) poses about the belief, the rest over
    the map; distinct slots either way."""
    loc = _mcl(room, scanner, diff_model, 0.25)
    loc.reset(None, None, mode="global")
    loc.load_belief(np.tile(TRUE, (500, 1)))
    slots, rows = loc._injection(500, 40)
    assert len(set(slots.tolist())) == 40 and rows.shape == (40, 3)
    near = np.hypot(*(rows[:, :2] - TRUE[:2]).T) < 1.0
    assert near[:10].all()  # the 10 re-spread ones come first
    assert near[10:].mean() < 0.5  # the map's: a 10 m x 8 m room


def test_respread_config_is_validated_and_set_only_in_the_v1_presets() -> None:
    for key, bad in (("global_respread", -0.1), ("global_respread", 1.5),
                     ("global_respread", math.nan), ("respread_xy", 0.0),
                     ("respread_xy", -0.2), ("respread_heading", 0.0),
                     ("respread_heading", math.inf)):  # fmt: skip
        with pytest.raises(ValueError, match=key):
            from_mapping(LocaliserConfig, {"mcl": {key: bad}})
    assert MclConfig().global_respread == 0.0  # v0: every injected particle over the map
    for vehicle in ("differential", "ackermann", "tricycle_front", "tricycle_rear"):
        assert localiser_realism("realistic", vehicle)["mcl"]["global_respread"] > 0.0
        assert "mcl" not in localiser_realism("ideal", vehicle)


def test_the_v1_env_re_spreads_after_a_global_start_only() -> None:
    """``PathFollow-v1``'s MCL (the realistic preset): a global start turns the re-spread on,
    the default (tracking) start leaves it off."""
    import gymnasium as gym

    import mobrob_gym  # noqa: F401  (registers the ids)

    for mode, want in (("global", True), ("tracking", False)):
        env = gym.make("mobrob_gym/PathFollow-v1", map="rooms", start={"localiser_mode": mode})
        env.reset(seed=0)
        loc = env.unwrapped.episode_view.localiser
        assert loc.config.global_respread == 0.25 and loc._respreading is want
        env.close()

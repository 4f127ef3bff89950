"""The Gaussian localisers' sideways motion noise (``config.lateral``): off by default, the
predict then exactly the one without it; on, exactly ``sigma_l^2 n n^T`` more in ``P``."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym  # noqa: F401  (registers the ids)
from mobrob_gym.config import from_mapping
from mobrob_gym.localisation import DeadReckoning, EkfConfig, ExtendedKalmanFilter
from mobrob_gym.localisation.config import LateralNoiseConfig, OdometryConfig
from mobrob_gym.localisation.gaussian_kernels import predict_gaussian
from mobrob_gym.localisation.gyro_odometry import GyroOdometry, encoder_motion
from mobrob_gym.localisation.linearise import propagate_jacobians
from mobrob_gym.localisation.realism import LOCALISER_REALISM
from mobrob_gym.world.kinematics import AckermannOdometry, DiffDriveOdometry, TricycleOdometry

MODELS = [DiffDriveOdometry(0.3), TricycleOdometry(0.5), TricycleOdometry(0.5, True),
          AckermannOdometry(0.6)]  # fmt: skip
LATERAL = LateralNoiseConfig(a_rel=0.02, a_turn=1.0, a_abs=0.001)


def _increments(model, rng):
    u = rng.normal(0.03, 0.02, model.n_increments)
    if model.n_increments == 2 and isinstance(model, TricycleOdometry):
        u[1] = rng.uniform(-0.5, 0.5)  # a steering angle [rad]
    if isinstance(model, AckermannOdometry):
        u[2] = rng.uniform(-0.4, 0.4)
    return u


def _start(loc, rng):
    loc.reset(np.array([*rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]),
              rng.uniform(0.01, 0.2, 3))  # fmt: skip


def _kernel_predict(loc, x, p, u, dtheta=None):
    """The predict as the code without the sideways term computes it: the compiled kernel on
    the model's increments, or on ``(forward, dtheta)`` with the gyro."""
    out_x, out_p = np.empty(3), np.empty((3, 3))
    if dtheta is None:
        predict_gaussian(x, p, u, loc._rel, loc._abs, *loc.model.compiled_motion(), 1e-6,
                         out_x, out_p)  # fmt: skip
    else:
        v = np.array([encoder_motion(loc.model, u)[0], dtheta])
        predict_gaussian(x, p, v, loc._gyro_rel, loc._gyro_abs, *GyroOdometry().compiled_motion(),
                         1e-6, out_x, out_p)  # fmt: skip
    return out_x, out_p


@pytest.mark.parametrize("model", MODELS, ids=repr)
@pytest.mark.parametrize("cls", [DeadReckoning, ExtendedKalmanFilter])
@pytest.mark.parametrize("gyro", [False, True])
def test_default_predict_is_the_predict_without_the_term_bit_for_bit(model, cls, gyro) -> None:
    rng = np.random.default_rng(3)
    loc = cls(model)
    assert not loc.config.lateral.active and loc._lateral is None
    _start(loc, rng)
    for _ in range(40):
        u = _increments(model, rng)
        dtheta = float(rng.normal(0.0, 0.05)) if gyro else None
        want_x, want_p = _kernel_predict(loc, loc.x, loc.P, u, dtheta)
        loc.predict(u, dtheta=dtheta)
        assert np.array_equal(loc.x, want_x) and np.array_equal(loc.P, want_p)


def test_default_numeric_jacobian_predict_is_unchanged_bit_for_bit() -> None:
    model = DiffDriveOdometry(0.3)
    rng = np.random.default_rng(4)
    ekf = ExtendedKalmanFilter(model, config=EkfConfig(jacobian="numeric"))
    _start(ekf, rng)
    for _ in range(20):
        u = _increments(model, rng)
        std = ekf._rel * np.abs(u) + ekf._abs
        x, f, g = propagate_jacobians(model, ekf.x, u, step=1e-6, analytic_pose=False)
        p = f @ ekf.P @ f.T + (g * std**2) @ g.T
        ekf.predict(u)
        assert np.array_equal(ekf.x, x) and np.array_equal(ekf.P, 0.5 * (p + p.T))


@pytest.mark.parametrize("model", MODELS, ids=repr)
@pytest.mark.parametrize("gyro", [False, True])
def test_the_term_adds_sigma_squared_across_the_new_heading(model, gyro) -> None:
    rng = np.random.default_rng(5)
    with_term = DeadReckoning(model, config=OdometryConfig(lateral=LATERAL))
    for _ in range(30):
        _start(with_term, rng)
        u = _increments(model, rng)
        dtheta = float(rng.normal(0.0, 0.05)) if gyro else None
        want_x, want_p = _kernel_predict(with_term, with_term.x, with_term.P, u, dtheta)
        with_term.predict(u, dtheta=dtheta)
        forward, turn = encoder_motion(model, u)
        turn = turn if dtheta is None else dtheta
        s = LATERAL.a_rel * abs(forward) + LATERAL.a_turn * abs(forward * turn) + LATERAL.a_abs
        n = np.array([-math.sin(want_x[2]), math.cos(want_x[2]), 0.0])
        assert np.array_equal(with_term.x, want_x)  # the mean does not move
        np.testing.assert_allclose(with_term.P - want_p, s * s * np.outer(n, n), atol=1e-15)
        # nothing along the new heading, nothing on the heading itself
        along = np.array([math.cos(want_x[2]), math.sin(want_x[2]), 0.0])
        assert along @ (with_term.P - want_p) @ along == pytest.approx(0.0, abs=1e-15)
        assert with_term.P[2, 2] == want_p[2, 2]


def test_the_ekf_passes_its_lateral_config_to_the_predict() -> None:
    ekf = ExtendedKalmanFilter(DiffDriveOdometry(0.3), config=EkfConfig(lateral=LATERAL))
    plain = ExtendedKalmanFilter(DiffDriveOdometry(0.3))
    assert ekf._lateral == LATERAL
    for loc in (ekf, plain):
        loc.reset(np.zeros(3), np.zeros(3))
        loc.predict(np.array([0.05, 0.05]))  # straight ahead along x: only a_rel and a_abs
    s = LATERAL.a_rel * 0.05 + LATERAL.a_abs
    np.testing.assert_allclose(ekf.P - plain.P, np.diag([0.0, s * s, 0.0]), atol=1e-18)


@pytest.mark.parametrize("key", ["a_rel", "a_turn", "a_abs"])
def test_bad_lateral_parameters_raise_naming_the_key(key) -> None:
    with pytest.raises(ValueError, match=f"lateral.{key} must be >= 0"):
        LateralNoiseConfig(**{key: -0.1})
    with pytest.raises(ValueError, match=f"lateral.{key}"):
        from_mapping(EkfConfig, {"lateral": {key: float("nan")}})


def test_v1_runs_the_ekf_with_the_sideways_terms_and_v0_without() -> None:
    assert "lateral" not in LOCALISER_REALISM["ideal"].get("ekf", {})
    want = LateralNoiseConfig(**LOCALISER_REALISM["realistic"]["ekf"]["lateral"])
    assert want.active and want.a_turn > 0 and want.a_rel > 0
    for env_id, lateral in (("mobrob_gym/PathFollow-v1", want),
                            ("mobrob_gym/PathFollow-v0", LateralNoiseConfig())):  # fmt: skip
        env = gym.make(env_id, localiser={"name": "ekf"})
        try:
            env.reset(seed=0)
            assert env.unwrapped.config.localiser.ekf.lateral == lateral
            built = env.unwrapped._episode.localiser._lateral
            assert built == (lateral if lateral.active else None)
        finally:
            env.close()

"""BatchPID is row-for-row the scalar mobrob_gym.control.PID."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.batch_pid import BatchPID, PIDGains
from mobrob_gym.control import PID


@pytest.mark.parametrize("tau", [0.0, 0.1])
def test_batch_pid_matches_scalar_pid(tau: float) -> None:
    rng = np.random.default_rng(0)
    n, steps, dt = 5, 60, 0.05
    gains = PIDGains(kp=1.3, ki=2.0, kd=0.2, limit=0.8, d_filter_tau=tau)
    batch = BatchPID(gains, dt, n)
    scalars = [PID(1.3, 2.0, 0.2, out_min=-0.8, out_max=0.8, d_filter_tau=tau) for _ in range(n)]
    setpoint = rng.uniform(-1.0, 1.0, n)
    for k in range(steps):
        meas = rng.uniform(-1.0, 1.0, n) * (1.0 if k % 20 else 3.0)
        reset = rng.random(n) < 0.05
        batch.reset(reset)
        for i in np.flatnonzero(reset):
            scalars[i].reset()
        u = batch.update(setpoint, meas)
        expected = [pid.update(setpoint[i], meas[i], dt) for i, pid in enumerate(scalars)]
        np.testing.assert_allclose(u, expected, rtol=1e-12, atol=1e-12)
    assert np.abs(batch.integral).max() > 0.0  # the integrator was exercised


def test_reset_only_touches_masked_rows() -> None:
    batch = BatchPID(PIDGains(kp=0.0, ki=1.0), 0.1, 3)
    for _ in range(3):
        batch.update(np.zeros(3), -np.ones(3))
    batch.reset(np.array([False, True, False]))
    np.testing.assert_allclose(batch.integral, [0.3, 0.0, 0.3])

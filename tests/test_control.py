"""PID controller: terms, clamp, anti-windup, derivative on measurement, reset, validation."""

from __future__ import annotations

import math

import pytest

from mobrob_gym.control import PID


def test_proportional_and_feedforward():
    pid = PID(2.0)
    assert pid.update(1.0, 0.25, 0.1) == pytest.approx(1.5)
    assert pid.update(1.0, 0.25, 0.1, feedforward=0.5) == pytest.approx(2.0)


def test_integral_accumulates_error_times_dt():
    pid = PID(0.0, ki=3.0)
    for _ in range(10):
        out = pid.update(1.0, 0.0, 0.01)
    assert out == pytest.approx(0.3)
    assert pid.integral == pytest.approx(0.3)


def test_output_clamp_and_conditional_anti_windup():
    pid = PID(1.0, ki=10.0, out_min=-1.0, out_max=1.0)
    for _ in range(100):
        assert pid.update(5.0, 0.0, 0.01) == 1.0
    # Frozen while saturated by a positive error: at most one dt of accumulation happened.
    assert pid.integral < 10.0 * 5.0 * 0.01 * 2
    # The error reverses: the output leaves saturation immediately.
    assert pid.update(0.0, 0.5, 0.01) < 0.0


@pytest.mark.parametrize("mode", ["conditional", "back_calculation"])
def test_anti_windup_beats_plain_integration(mode):
    """A saturated first-order plant: anti-windup recovers with far less overshoot."""

    def overshoot(anti_windup: str) -> float:
        pid = PID(0.5, ki=2.0, out_min=-1.0, out_max=1.0, anti_windup=anti_windup)
        y, peak, dt = 0.0, 0.0, 0.01
        for _ in range(2000):
            u = pid.update(3.0, y, dt)
            y += dt * (-y + 4.0 * u)  # saturated for a while: 4 u_max = 4 > 3
            peak = max(peak, y)
        assert y == pytest.approx(3.0, abs=1e-3)
        return peak - 3.0

    assert overshoot(mode) < 0.5 * overshoot("none")


def test_derivative_on_measurement_has_no_setpoint_kick():
    pid = PID(0.0, kd=1.0)
    assert pid.update(0.0, 0.0, 0.01) == 0.0
    assert pid.update(10.0, 0.0, 0.01) == 0.0  # setpoint step: no kick
    assert pid.update(10.0, 0.1, 0.01) == pytest.approx(-10.0)  # measurement rises: damping


def test_derivative_filter_smooths():
    raw = PID(0.0, kd=1.0)
    filt = PID(0.0, kd=1.0, d_filter_tau=0.09)
    raw.update(0.0, 0.0, 0.01)
    filt.update(0.0, 0.0, 0.01)
    assert filt.update(0.0, 0.1, 0.01) == pytest.approx(0.1 * raw.update(0.0, 0.1, 0.01))


def test_integral_band():
    pid = PID(0.0, ki=1.0, i_band=0.5)
    pid.update(2.0, 0.0, 0.1)
    assert pid.integral == 0.0
    pid.update(0.4, 0.0, 0.1)
    assert pid.integral == pytest.approx(0.04)


def test_reset_clears_state():
    pid = PID(1.0, ki=1.0, kd=0.1)
    for k in range(5):
        pid.update(1.0, 0.1 * k, 0.01)
    pid.reset()
    assert pid.integral == 0.0 and pid.last_output == 0.0
    fresh = PID(1.0, ki=1.0, kd=0.1)
    assert pid.update(1.0, 0.3, 0.01) == fresh.update(1.0, 0.3, 0.01)


def test_closed_loop_settles_without_oscillation():
    pid = PID(2.0, ki=4.0, kd=0.05, d_filter_tau=0.02, out_min=-5, out_max=5)
    y, dt, hist = 0.0, 0.01, []
    for _ in range(1500):
        y += dt * (-y + pid.update(1.0, y, dt))
        hist.append(y)
    assert abs(hist[-1] - 1.0) < 1e-3
    assert max(hist[-100:]) - min(hist[-100:]) < 1e-3


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kp": -1.0}, r"kp must be >= 0"),
        ({"kp": 1.0, "ki": math.nan}, r"ki must be >= 0"),
        ({"kp": 1.0, "out_min": 1.0, "out_max": -1.0}, r"out_min < out_max"),
        ({"kp": 1.0, "anti_windup": "clip"}, r"anti_windup must be one of"),
        ({"kp": 1.0, "i_band": 0.0}, r"i_band must be > 0"),
    ],
)
def test_invalid_settings_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PID(**kwargs)

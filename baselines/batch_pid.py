"""A PID controller over a batch of independent rows (one per vector-env copy).

``mobrob_gym.control.PID`` is scalar (plain floats: it runs in the motors' hot loop); the
baselines drive ``n`` environments at once, so this is its vectorised twin with the same law
and the same ``"conditional"`` anti-windup::

    e = setpoint - measurement
    u = kp * e + I + d,          I += ki * e * dt  unless that pushes a clamped u further out
    d = -kd * (measurement - previous measurement) / dt   (0 on a row's first step),
        low-pass filtered with time constant d_filter_tau [s] if > 0
    u clipped to [-limit, limit]

Row ``i`` of :class:`BatchPID` gives exactly what one ``mobrob_gym.control.PID(kp, ki, kd,
out_min=-limit, out_max=limit, d_filter_tau=...)`` gives on row ``i``'s sequence (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mobrob_gym.config import check_nonneg, check_positive

__all__ = ["BatchPID", "PIDGains"]


@dataclass(frozen=True)
class PIDGains:
    """Gains and limits of one PID loop; ``u`` has the unit of ``kp * e``."""

    kp: float = 1.0  # proportional gain [u/e]
    ki: float = 0.0  # integral gain [u/(e*s)]
    kd: float = 0.0  # derivative gain on the measurement [u*s/e]
    limit: float = math.inf  # output clamp |u| <= limit [u]
    d_filter_tau: float = 0.0  # time constant of the D-term low-pass [s] (0: none)

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "d_filter_tau"):
            check_nonneg(name, getattr(self, name))
        if self.limit != math.inf:
            check_positive("limit", self.limit)


class BatchPID:
    """PID on ``(n,)`` arrays with per-row integrator and derivative memory.

    Args:
        gains: the loop's gains and limits.
        dt: the control period [s].
        n: number of rows.
    """

    def __init__(self, gains: PIDGains, dt: float, n: int) -> None:
        self.gains = gains
        self.dt = check_positive("dt", dt, "s")
        self.integral = np.zeros(n)  # [u]
        self.prev_meas = np.zeros(n)
        self.d_state = np.zeros(n)  # [u]
        self.fresh = np.ones(n, dtype=bool)

    def reset(self, mask: np.ndarray) -> None:
        """Clear the integrator and derivative memory of rows where ``mask`` is True."""
        self.integral[mask] = 0.0
        self.d_state[mask] = 0.0
        self.fresh[mask] = True

    def update(self, setpoint: np.ndarray | float, measurement: np.ndarray) -> np.ndarray:
        """One control step: the clamped outputs ``(n,)``; updates the per-row state."""
        g = self.gains
        dt = self.dt
        error = setpoint - measurement
        if g.kd > 0.0:
            raw = np.where(self.fresh, 0.0, -g.kd * (measurement - self.prev_meas) / dt)
            if g.d_filter_tau > 0.0:
                alpha = dt / (g.d_filter_tau + dt)
                self.d_state = np.where(
                    self.fresh, raw, self.d_state + (raw - self.d_state) * alpha
                )
            else:
                self.d_state = raw
            d_term = self.d_state
        else:
            d_term = 0.0
        self.prev_meas = np.array(measurement, dtype=float, copy=True)
        self.fresh[:] = False
        p_term = g.kp * error
        trial = self.integral + g.ki * error * dt
        u = p_term + trial + d_term
        frozen = ((u > g.limit) & (error > 0.0)) | ((u < -g.limit) & (error < 0.0))
        self.integral = np.where(frozen, self.integral, trial)
        u = np.where(frozen, p_term + self.integral + d_term, u)
        return np.clip(u, -g.limit, g.limit)

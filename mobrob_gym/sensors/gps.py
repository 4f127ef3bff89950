"""GPS: noisy absolute position fixes at their own rate, with dropout windows.

Fixes fall due at ``t = k / rate_hz`` [s] (k = 0, 1, ...): ``read(t, xy, rng)`` returns a fix
``xy + N(0, std^2 I)`` (2,) [m] on the first call at or after a due time (one fix per due
time, however many calls), else None. A fix due inside a dropout window
``t_start <= t < t_end`` [s] is lost (None). ``reset()`` starts the clock over (before t = 0).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mobrob_gym.config import check_finite, check_nonneg, check_positive

__all__ = ["Gps", "GpsConfig"]


@dataclass(frozen=True)
class GpsConfig:
    """GPS receiver parameters."""

    std: float = 0.5  # position noise per axis [m]
    rate_hz: float = 1.0  # fixes per second [Hz]
    dropouts: tuple[tuple[float, float], ...] = ()  # windows (t_start, t_end) without fixes [s]

    def __post_init__(self) -> None:
        check_nonneg("gps.std", self.std, "m")
        check_positive("gps.rate_hz", self.rate_hz, "Hz")
        windows = tuple(tuple(w) for w in self.dropouts)
        for i, w in enumerate(windows):
            if len(w) != 2:
                raise ValueError(f"gps.dropouts[{i}] must be (t_start, t_end) [s], got {w!r}")
            t0 = check_finite(f"gps.dropouts[{i}][0]", w[0], "s")
            t1 = check_finite(f"gps.dropouts[{i}][1]", w[1], "s")
            if t1 <= t0:
                raise ValueError(f"gps.dropouts[{i}] must have t_end > t_start [s], got {w!r}")
        object.__setattr__(self, "dropouts", tuple((float(a), float(b)) for a, b in windows))

    def scaled(self, factor: float) -> GpsConfig:
        """This config with its noise std multiplied by ``factor`` [-]."""
        return dataclasses.replace(self, std=self.std * factor)


class Gps:
    """``read(t, xy, rng) -> (2,) | None``: a fix when one is due and not in a dropout."""

    def __init__(self, config: GpsConfig | None = None) -> None:
        self.config = config if config is not None else GpsConfig()
        self._last_k = -1

    def reset(self) -> None:
        """Start over: the next call at t >= 0 gets the fix due at t = 0."""
        self._last_k = -1

    def in_dropout(self, t: float) -> bool:
        """Is ``t`` [s] inside one of the dropout windows?"""
        return any(t0 <= t < t1 for t0, t1 in self.config.dropouts)

    def read(self, t: float, xy: np.ndarray, rng: np.random.Generator) -> np.ndarray | None:
        """The fix due at or before ``t`` [s] if not yet given, from the true ``xy`` [m]."""
        cfg = self.config
        k = math.floor(t * cfg.rate_hz + 1e-9)
        if k <= self._last_k or t < 0.0:
            return None
        self._last_k = k
        if self.in_dropout(t):
            return None
        return np.array((float(xy[0]), float(xy[1]))) + rng.normal(0.0, cfg.std, 2)

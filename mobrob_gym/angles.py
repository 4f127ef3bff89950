"""Angle helpers shared by every subsystem. Angles in [rad], counter-clockwise from +x."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["circular_mean", "wrap_angle"]


_PI = math.pi
_TWO_PI = 2.0 * math.pi


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap ``angle`` [rad] into [-pi, pi). Works on scalars and arrays (elementwise).

    Scalars (Python or numpy floats and ints) take a plain-float path: Python's float ``%``
    is numpy's ``remainder`` (same algorithm), so both paths give bit-identical results.
    """
    if isinstance(angle, float | int) and not isinstance(angle, bool):
        return (float(angle) + _PI) % _TWO_PI - _PI
    wrapped = (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
    return wrapped if np.ndim(angle) else float(wrapped)


def circular_mean(angles: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Weighted circular mean [rad] of ``angles`` [rad]: ``atan2(sum w sin, sum w cos)``."""
    angles = np.asarray(angles, dtype=float)
    if weights is None:
        return float(np.arctan2(np.sin(angles).mean(), np.cos(angles).mean()))
    weights = np.asarray(weights, dtype=float)
    return float(np.arctan2(weights @ np.sin(angles), weights @ np.cos(angles)))

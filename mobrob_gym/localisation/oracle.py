"""The oracle localiser: reports the true pose. For ABLATION ONLY.

It reads ``readings.true_pose`` (the simulator's ground truth, which no real robot has) and
claims zero covariance. Use it to measure what localisation costs a controller (compare a
policy under ``oracle`` with the same policy under ``mcl``), never as a realistic setting.
Before the first update it reports the pose given to :meth:`reset` (``valid=False`` if none).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobrob_gym.localisation.base import (
    Estimate,
    Localiser,
    check_mode,
    check_pose,
    check_spread,
    reading,
)

__all__ = ["OracleLocaliser"]


class OracleLocaliser(Localiser):
    """True pose, zero covariance (ablation only; see the module docstring)."""

    name = "oracle"

    def __init__(self) -> None:
        self._pose: np.ndarray | None = None

    def reset(
        self,
        pose: np.ndarray | None = None,
        spread: np.ndarray | None = None,
        mode: str = "tracking",
    ) -> None:
        check_mode(mode)
        check_spread(spread)
        self._pose = None if pose is None else check_pose(pose)

    def predict(self, increments: np.ndarray) -> None:
        """Nothing to do: the next :meth:`update` brings the true pose."""

    def update(self, readings: Any) -> None:
        truth = reading(readings, "true_pose")
        if truth is None:
            raise ValueError("the oracle localiser needs readings.true_pose (ablation only)")
        self._pose = check_pose(truth, "readings.true_pose")

    def estimate(self) -> Estimate:
        if self._pose is None:
            return Estimate(np.zeros(3), np.zeros((3, 3)), 1.0, False)
        return Estimate(self._pose.copy(), np.zeros((3, 3)), 1.0, True)

"""Dead reckoning: integrate the vehicle's odometry equations, grow an honest covariance.

The pose follows the odometry equations exactly (``model.propagate``; ``docs/theory.md``, dead
reckoning); nothing ever corrects it, so it drifts without bound. Its covariance grows by the
linearised error model (the EKF's predict step without corrections)::

    P' = F P F^T + G diag(sigma_u^2) G^T

with ``F = df/dpose``, ``G = df/du`` (``linearise.py``) and ``sigma_u`` the motion-noise std
of each increment (distance kind: ``a_rel |d| + a_abs`` [m], angle kind: ``a_angle`` [rad]).
Wheel slip and collisions are not in the model, so the true error can exceed this covariance.
For the stock odometry models with the closed-form ``F`` the predict runs compiled
(:func:`~mobrob_gym.localisation.gaussian_kernels.predict_gaussian`, equal to rounding).

With ``use_gyro`` a step with a gyro reading predicts on ``(forward, dtheta)``
(:class:`~mobrob_gym.localisation.gyro_odometry.GyroOdometry`): ``G`` then has the columns
``(cos, sin, 0)(theta')`` and ``(-forward sin, forward cos, 1)(theta')``, the turn's std is
``gyro_abs + gyro_rel |dtheta|``.

Sideways noise (``config.lateral``, :class:`~mobrob_gym.localisation.config.LateralNoiseConfig`;
zero by default): the increments move the pose only along its new heading, so ``G Q_u G^T``
never widens the belief across it. With ``sigma_l = a_rel |forward| + a_turn |forward dtheta|
+ a_abs`` [m] (``forward``, ``dtheta`` the step's travel and turn) the predict adds::

    P'[:2, :2] += sigma_l^2 n n^T,    n = (-sin theta', cos theta')

(the column ``(-sin theta', cos theta', 0)`` of a sideways input appended to ``G``). With all
terms zero this is skipped: the predict is the one without it, bit for bit.

Global mode (no known start) starts at the centre of the map's bounds with the std of a uniform
distribution over them (``width / sqrt(12)``, heading ``pi / sqrt(3)``): it never converges.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle
from mobrob_gym.localisation.base import (
    Estimate,
    Localiser,
    check_mode,
    check_pose,
    check_spread,
    increment_std,
    increments_error,
    kind_masks,
)
from mobrob_gym.localisation.config import MotionNoiseConfig, OdometryConfig
from mobrob_gym.localisation.gaussian_kernels import predict_gaussian
from mobrob_gym.localisation.gyro_odometry import GyroOdometry, encoder_motion
from mobrob_gym.localisation.linearise import propagate_jacobians

__all__ = ["DeadReckoning"]


class DeadReckoning(Localiser):
    """Odometry-only localiser with a linearised covariance (see the module docstring)."""

    name = "odometry"

    def __init__(
        self,
        odometry_model: Any,
        map: Any = None,
        config: OdometryConfig | None = None,
        *,
        use_gyro: bool = False,
    ) -> None:
        cfg = config or OdometryConfig()
        self.use_gyro = bool(use_gyro)
        self.model = odometry_model
        self.map = map
        self.config = cfg
        self._noise: MotionNoiseConfig = cfg.motion_noise
        self._distance_mask, _ = kind_masks(odometry_model)
        self._analytic = True
        self._fd_step = 1e-6
        n = cfg.motion_noise
        self._rel = np.where(self._distance_mask, n.a_rel, 0.0)  # std = rel |u| + abs
        self._abs = np.where(self._distance_mask, n.a_abs, n.a_angle)
        compiled = getattr(odometry_model, "compiled_motion", None)
        self._motion = compiled() if compiled is not None else None  # stock models
        self._gyro_model = GyroOdometry()  # predict(..., dtheta): (forward, turn) increments
        self._gyro_rel = np.array([n.a_rel, n.gyro_rel])
        self._gyro_abs = np.array([n.a_abs, n.gyro_abs])
        self._gyro_motion = self._gyro_model.compiled_motion()
        lat = getattr(cfg, "lateral", None)
        self._lateral = lat if lat is not None and lat.active else None
        self.x: np.ndarray | None = None
        self.P: np.ndarray | None = None

    def reset(
        self,
        pose: np.ndarray | None = None,
        spread: np.ndarray | None = None,
        mode: str = "tracking",
    ) -> None:
        mode = check_mode(mode)
        if mode == "global":
            if self.map is None:
                raise ValueError(f"{self.name}: global mode needs a map (its bounds)")
            xmin, ymin, xmax, ymax = (float(b) for b in self.map.bounds)
            self.x = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2, 0.0])
            std = np.array([(xmax - xmin), (ymax - ymin), 2 * math.pi]) / math.sqrt(12.0)
        else:
            if pose is None:
                raise ValueError(f"{self.name}: tracking mode needs a start pose (3,)")
            self.x = check_pose(pose)
            std = check_spread(spread)
        self.P = np.diag(std**2)

    def _require(self) -> None:
        if self.x is None:
            raise RuntimeError(f"{self.name}: call reset() before predict/update/estimate")

    def predict(self, increments: np.ndarray, dtheta: float | None = None) -> None:
        self._require()
        u = np.asarray(increments, dtype=np.float64).reshape(-1)
        if u.size != self._distance_mask.size or not np.all(np.isfinite(u)):
            raise increments_error(increments, self.model, self._distance_mask.size)
        if dtheta is not None:  # gyro-aided: the encoders' forward travel, the gyro's turn
            self._predict_gyro(u, float(dtheta))
            return
        if self._motion is not None and self._analytic:  # one compiled pass, the same model
            x, p = np.empty(3), np.empty((3, 3))
            predict_gaussian(self.x, self.P, u, self._rel, self._abs, *self._motion,
                             self._fd_step, x, p)  # fmt: skip
            self.x, self.P = x, p
            self._add_lateral(u, None)
            return
        n = self._noise
        std = increment_std(u, self._distance_mask, n.a_rel, n.a_abs, n.a_angle)
        x, f, g = propagate_jacobians(
            self.model, self.x, u, step=self._fd_step, analytic_pose=self._analytic
        )
        p = f @ self.P @ f.T + (g * std**2) @ g.T
        self.x = x
        self.P = 0.5 * (p + p.T)
        self._add_lateral(u, None)

    def _add_lateral(self, u: np.ndarray, motion: tuple[float, float] | None) -> None:
        """Add the sideways noise (module docstring) of the step ``u`` (its ``(forward,
        dtheta)`` when the caller has it) to ``P``; nothing when ``config.lateral`` is zero."""
        lat = self._lateral
        if lat is None:
            return
        forward, dtheta = motion if motion is not None else encoder_motion(self.model, u)
        s = lat.a_rel * abs(forward) + lat.a_turn * abs(forward * dtheta) + lat.a_abs
        n = np.array([-math.sin(self.x[2]), math.cos(self.x[2])])
        p = self.P.copy()
        p[:2, :2] += (s * s) * np.outer(n, n)
        self.P = p

    def _predict_gyro(self, u: np.ndarray, dtheta: float) -> None:
        """:meth:`predict` on ``(forward, dtheta)`` through :class:`GyroOdometry` with the
        gyro's noise model (``gyro_abs + gyro_rel |dtheta|`` on the turn)."""
        if not math.isfinite(dtheta):
            raise ValueError(f"dtheta must be finite [rad], got {dtheta}")
        v = np.array([encoder_motion(self.model, u)[0], dtheta])
        x, p = np.empty(3), np.empty((3, 3))
        predict_gaussian(self.x, self.P, v, self._gyro_rel, self._gyro_abs, *self._gyro_motion,
                         self._fd_step, x, p)  # fmt: skip
        self.x, self.P = x, p
        self._add_lateral(u, (float(v[0]), dtheta))

    def update(self, readings: Any) -> None:
        """Dead reckoning ignores the sensors."""
        self._require()

    def estimate(self) -> Estimate:
        if self.x is None:
            return Estimate(np.zeros(3), np.zeros((3, 3)), 1.0, False)
        pose = self.x.copy()
        pose[2] = wrap_angle(pose[2])
        valid = bool(np.all(np.isfinite(pose)) and np.all(np.isfinite(self.P)))
        return Estimate(pose, self.P.copy(), 1.0, valid)

"""Extended Kalman filter on the vehicle's odometry model, linearised (``docs/theory.md``, EKF).

State ``x = (x, y, theta)`` [m, m, rad], covariance ``P`` (3, 3).

Predict (as dead reckoning, ``dead_reckoning.py``): ``x' = f(x, u)`` by ``model.propagate``;
``P' = F P F^T + G Q_u G^T`` with ``F = df/dx``, ``G = df/du`` (``linearise.py``: ``F`` closed
form or numeric, ``G`` numeric, from one stacked ``propagate`` call) and ``Q_u`` the diagonal
increment noise (``a_rel |d| + a_abs`` [m] for distances, ``a_angle`` [rad] for angles)^2,
plus the sideways noise ``config.lateral`` across the new heading (zero by default; see
``dead_reckoning.py``).

Correct, for each measurement group present in the readings::

    K = P H^T (H P H^T + R)^-1 ;  x += K nu ;  P = (I - K H) P (I - K H)^T + K R K^T  (Joseph)

- GPS ``z = (x, y)``: ``H = [[1, 0, 0], [0, 1, 0]]``, ``R = gps_std^2 I``.
- Compass ``z = theta``: ``H = [0, 0, 1]``, innovation ``nu = wrap(z - theta)``.
- Beacons, rows ``[landmark index, range, bearing]`` (bearing in the robot frame): data
  association by the landmark index, or for anonymous rows (index -1) by gated nearest
  neighbour (:meth:`ExtendedKalmanFilter.associate`: the landmark with the smallest
  Mahalanobis distance, accepted within ``association_gate``, the chi-square quantile; Thrun
  et al., *Probabilistic Robotics*, sec. 7.5; Bar-Shalom & Fortmann 1988); predicted
  ``r = |l - p|``, ``b = wrap(atan2(dy, dx) - theta)``; all sightings are stacked into one
  update (bearing innovations wrapped).

The GPS and compass updates (``H`` a row selection) run compiled
(:func:`~mobrob_gym.localisation.gaussian_kernels.correct_direct`, equal to the numpy
``_correct`` to rounding); the beacons' stacked update is numpy.

Gating (``gate_chi2 > 0``): a measurement (GPS fix, compass reading, single sighting) whose
Mahalanobis distance ``nu^T S^-1 nu`` exceeds ``gate_chi2`` is dropped. Global mode starts
from a wide Gaussian over the map (as dead reckoning does); absolute sensors pull it in.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle
from mobrob_gym.localisation.base import reading
from mobrob_gym.localisation.config import EkfConfig, OdometryConfig
from mobrob_gym.localisation.dead_reckoning import DeadReckoning
from mobrob_gym.localisation.gaussian_kernels import correct_direct

__all__ = ["ExtendedKalmanFilter"]

_XY, _HEADING = np.array([0, 1]), np.array([2])  # the state components GPS and compass see


class ExtendedKalmanFilter(DeadReckoning):
    """EKF fusing odometry with GPS, compass and beacon sightings (see the module docstring)."""

    name = "ekf"

    def __init__(
        self,
        odometry_model: Any,
        map: Any = None,
        config: EkfConfig | None = None,
        *,
        use_gyro: bool = False,
    ) -> None:
        cfg = config or EkfConfig()
        super().__init__(
            odometry_model,
            map,
            OdometryConfig(motion_noise=cfg.motion_noise, lateral=cfg.lateral),
            use_gyro=use_gyro,
        )
        self.config = cfg
        self._analytic = cfg.jacobian == "analytic"
        self._fd_step = cfg.fd_step
        lm = None if map is None else getattr(map, "landmarks", None)
        self._landmarks = np.zeros((0, 2)) if lm is None else np.asarray(lm, float).reshape(-1, 2)
        self.n_rejected = 0  # measurements dropped by the gate since reset
        self.n_unassociated = 0  # anonymous sightings outside every landmark's gate
        self._direct = all(getattr(type(self), m) is getattr(ExtendedKalmanFilter, m)
                           for m in ("_gate", "_correct"))  # fmt: skip  # compiled updates

    def reset(
        self,
        pose: np.ndarray | None = None,
        spread: np.ndarray | None = None,
        mode: str = "tracking",
    ) -> None:
        super().reset(pose, spread, mode)
        self.n_rejected = self.n_unassociated = 0

    # -- the Kalman correction --------------------------------------------------------------
    def _correct(self, h: np.ndarray, nu: np.ndarray, r: np.ndarray) -> None:
        p = self.P
        s = h @ p @ h.T + r
        k = np.linalg.solve(s, h @ p).T  # P H^T S^-1 (S symmetric)
        self.x = self.x + k @ nu
        self.x[2] = wrap_angle(self.x[2])
        i_kh = np.eye(3) - k @ h
        p = i_kh @ p @ i_kh.T + k @ r @ k.T
        self.P = 0.5 * (p + p.T)

    def _correct_direct(self, idx: np.ndarray, nu: np.ndarray, var: float) -> None:
        """The gated update by a measurement of the components ``idx`` (GPS: x, y; compass:
        the heading) with innovation ``nu`` and noise variance ``var`` each: compiled
        (:func:`~mobrob_gym.localisation.gaussian_kernels.correct_direct`; the numpy
        :meth:`_gate` and :meth:`_correct` with ``H`` the row selection, to rounding; those
        two themselves when a subclass overrides either)."""
        if not self._direct:  # a subclass's own gate or correction
            h, r_mat = np.eye(3)[idx], np.eye(idx.shape[0]) * var
            if self._gate(h, nu, r_mat):
                self._correct(h, nu, r_mat)
            return
        x, p = np.empty(3), np.empty((3, 3))
        r = np.full(idx.shape[0], float(var))
        if correct_direct(self.x, self.P, idx, nu, r, float(self.config.gate_chi2), x, p):
            self.x, self.P = x, p
        else:
            self.n_rejected += 1

    def _gate(self, h: np.ndarray, nu: np.ndarray, r: np.ndarray) -> bool:
        gate = self.config.gate_chi2
        if gate <= 0.0:
            return True
        s = h @ self.P @ h.T + r
        if float(nu @ np.linalg.solve(s, nu)) <= gate:
            return True
        self.n_rejected += 1
        return False

    def update(self, readings: Any) -> None:
        self._require()
        sm = self.config.sensors
        gps = reading(readings, "gps") if sm.use_gps else None
        if gps is not None:
            z = np.asarray(gps, dtype=np.float64).reshape(2)
            self._correct_direct(_XY, z - self.x[:2], sm.gps_std**2)
        compass = reading(readings, "compass") if sm.use_compass else None
        if compass is not None:
            nu = np.array([wrap_angle(float(compass) - self.x[2])])
            self._correct_direct(_HEADING, nu, sm.compass_std**2)
        beacons = reading(readings, "beacons") if sm.use_beacons else None
        if beacons is not None and np.size(beacons):
            self._correct_beacons(np.asarray(beacons, dtype=np.float64).reshape(-1, 3))

    def associate(self, sightings: np.ndarray) -> np.ndarray:
        """Gated nearest-neighbour data association of anonymous ``sightings`` (S, 3) ``[-1,
        range [m], bearing [rad]]``: for each, the landmark whose predicted measurement is
        nearest in Mahalanobis distance ``nu^T S_j^-1 nu`` (``S_j = H_j P H_j^T + R``), or
        -1 when even that one lies beyond ``association_gate`` (an unmapped reflector, a
        clutter echo). Returns the landmark indexes (S,) int64; counts the rejected ones in
        ``n_unassociated``."""
        lm = self._landmarks
        n = sightings.shape[0]
        if lm.shape[0] == 0:
            self.n_unassociated += n
            return np.full(n, -1, dtype=np.int64)
        sm = self.config.sensors
        d = lm - self.x[:2]  # (L, 2)
        q = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        r_hat = np.sqrt(q)
        h = np.zeros((lm.shape[0], 2, 3))
        h[:, 0, 0] = -d[:, 0] / r_hat
        h[:, 0, 1] = -d[:, 1] / r_hat
        h[:, 1, 0] = d[:, 1] / q
        h[:, 1, 1] = -d[:, 0] / q
        h[:, 1, 2] = -1.0
        s_inv = np.linalg.inv(
            h @ self.P @ h.transpose(0, 2, 1)
            + np.diag([sm.beacon_range_std**2, sm.beacon_bearing_std**2])
        )  # (L, 2, 2)
        nu = np.empty((n, lm.shape[0], 2))
        nu[:, :, 0] = sightings[:, 1:2] - r_hat
        b_hat = np.arctan2(d[:, 1], d[:, 0]) - self.x[2]
        nu[:, :, 1] = wrap_angle(sightings[:, 2:3] - b_hat)
        m2 = np.einsum("sli,lij,slj->sl", nu, s_inv, nu)
        best = np.argmin(m2, axis=1)
        ok = m2[np.arange(n), best] <= self.config.association_gate
        self.n_unassociated += int((~ok).sum())
        return np.where(ok, best, -1).astype(np.int64)

    def _correct_beacons(self, sightings: np.ndarray) -> None:
        sm = self.config.sensors
        idx = sightings[:, 0].astype(np.int64)
        anonymous = idx < 0
        if anonymous.any():
            idx[anonymous] = self.associate(sightings[anonymous])
            sightings = sightings[idx >= 0]
            idx = idx[idx >= 0]
            if idx.size == 0:
                return
        if np.any(idx >= self._landmarks.shape[0]):
            raise ValueError(
                f"beacon landmark index out of range 0..{self._landmarks.shape[0] - 1}: "
                f"{idx.tolist()} (does the map have the landmarks the sensor sees?)"
            )
        d = self._landmarks[idx] - self.x[:2]
        q = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        rng_pred = np.sqrt(q)
        nu = np.empty((idx.size, 2))
        nu[:, 0] = sightings[:, 1] - rng_pred
        nu[:, 1] = wrap_angle(sightings[:, 2] - (np.arctan2(d[:, 1], d[:, 0]) - self.x[2]))
        h = np.zeros((idx.size, 2, 3))
        h[:, 0, 0] = -d[:, 0] / rng_pred
        h[:, 0, 1] = -d[:, 1] / rng_pred
        h[:, 1, 0] = d[:, 1] / q
        h[:, 1, 1] = -d[:, 0] / q
        h[:, 1, 2] = -1.0
        r1 = np.diag([sm.beacon_range_std**2, sm.beacon_bearing_std**2])
        keep = np.ones(idx.size, dtype=bool)
        if self.config.gate_chi2 > 0.0:
            s = h @ self.P @ h.transpose(0, 2, 1) + r1
            m2 = np.einsum("ni,ni->n", nu, np.linalg.solve(s, nu[:, :, None])[:, :, 0])
            keep = m2 <= self.config.gate_chi2
            self.n_rejected += int((~keep).sum())
        if not keep.any():
            return
        m = int(keep.sum())
        self._correct(h[keep].reshape(2 * m, 3), nu[keep].reshape(2 * m), np.kron(np.eye(m), r1))

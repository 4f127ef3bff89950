"""Beacon sensor: range-bearing sightings of the map's landmarks.

A landmark ``j`` at ``(lx, ly)`` [m] is sighted from pose ``(x, y, theta)`` if its true range
is at most ``max_range`` [m], its bearing lies within ``+-fov/2`` [rad] of the heading, (with
``line_of_sight``) no wall crosses the open segment from the robot to it, and it passes the
``detect_prob`` draw. Each sighting is a row ``[j, range + N(0, range_std), wrap(bearing +
N(0, bearing_std))]`` ([-], [m], [rad] robot frame), range clipped at 0; rows in ascending
``j``. No sighting gives a ``(0, 3)`` array.

With ``anonymous`` the sensor cannot tell the landmarks apart (retro-reflectors seen by a
lidar, for one): every row's index is ``-1`` and the rows are sorted by bearing, so neither
the index nor the order says which landmark was seen. The localiser must associate each
sighting with a landmark of its map itself (the EKF by gated nearest neighbour, MCL by the
best landmark per particle). The draws are the same as with identities.

:meth:`BeaconSensor.read` runs the visibility test and the rows' assembly as two compiled
passes (:func:`visible_landmarks`, :func:`assemble_sightings`), the range and the bearing's
``hypot``/``arctan2`` and the draws in numpy, as :meth:`BeaconSensor.read_numpy` (the
reference, ``tests/sensors/test_beacons_compiled.py``) does: the same rows, float for float.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mobrob_gym.config import check_in_range, check_nonneg, check_positive
from mobrob_gym.jit import kernel
from mobrob_gym.sensors.raycast import as_walls

__all__ = ["BeaconConfig", "BeaconSensor", "assemble_sightings", "segments_blocked",
           "visible_landmarks"]  # fmt: skip

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_NO_WALLS = np.zeros((0, 4))


@dataclass(frozen=True)
class BeaconConfig:
    """Beacon (landmark) sensor parameters."""

    max_range: float = 6.0  # landmarks farther than this are not seen [m]
    fov: float = 2.0 * math.pi  # field of view centred on the heading [rad]
    range_std: float = 0.05  # Gaussian noise on the range [m]
    bearing_std: float = 0.02  # Gaussian noise on the bearing [rad]
    detect_prob: float = 1.0  # chance that a visible landmark is reported [-]
    line_of_sight: bool = True  # walls hide landmarks behind them
    anonymous: bool = False  # rows carry index -1, sorted by bearing (no identities)

    def __post_init__(self) -> None:
        check_positive("beacons.max_range", self.max_range, "m")
        check_in_range("beacons.fov", self.fov, 1e-9, 2.0 * math.pi, "rad")
        check_nonneg("beacons.range_std", self.range_std, "m")
        check_nonneg("beacons.bearing_std", self.bearing_std, "rad")
        check_in_range("beacons.detect_prob", self.detect_prob, 0.0, 1.0)
        if not isinstance(self.line_of_sight, bool):
            raise ValueError(f"beacons.line_of_sight must be a bool, got {self.line_of_sight!r}")
        if not isinstance(self.anonymous, bool):
            raise ValueError(f"beacons.anonymous must be a bool, got {self.anonymous!r}")

    def scaled(self, factor: float) -> BeaconConfig:
        """This config with its noise stds multiplied by ``factor`` [-]."""
        return dataclasses.replace(
            self, range_std=self.range_std * factor, bearing_std=self.bearing_std * factor
        )


def segments_blocked(origin: np.ndarray, targets: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """``(M,)`` bool: does any wall cross the segment from ``origin (2,)`` to each target?

    Touching at the target itself (``t = 1``) does not block, so a landmark mounted on a wall
    stays visible from the wall's own side.
    """
    w = as_walls(walls)
    targets = np.asarray(targets, dtype=np.float64).reshape(-1, 2)
    if w.shape[0] == 0 or targets.shape[0] == 0:
        return np.zeros(targets.shape[0], dtype=bool)
    d = targets - origin  # (M, 2)
    p = w[:, :2] - origin  # (W, 2)
    e = w[:, 2:] - w[:, :2]
    den = d[:, :1] * e[:, 1] - d[:, 1:] * e[:, 0]  # cross(d, e) (M, W)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (p[:, 0] * e[:, 1] - p[:, 1] * e[:, 0]) / den  # along the sight line
        t = (p[:, 0] * d[:, 1:] - p[:, 1] * d[:, :1]) / den  # along the wall
    hit = (s >= 0.0) & (s < 1.0 - 1e-9) & (t >= 0.0) & (t <= 1.0)
    return hit.any(axis=1)


@kernel
def visible_landmarks(
    lm, x, y, th, dist, angle, max_range, half_fov, walls, bearing, idx
):  # pragma: no cover - compiled
    """The landmarks ``lm`` (L, 2) [m] seen from ``(x, y, th)`` before the detection draw,
    as :meth:`BeaconSensor.read_numpy` finds them: ``bearing`` (L,) [rad] gets every
    landmark's wrapped bearing ``(angle - th + pi) % 2 pi - pi`` (``angle`` the world-frame
    ``arctan2``), ``idx`` (L,) the indexes, ascending, with ``dist`` (L,) [m] at most
    ``max_range``, ``|bearing|`` at most ``half_fov`` (NaN: no field-of-view test) and,
    when ``walls`` (W, 4) has rows, no wall crossing the sight line (:func:`segments_blocked`'s
    test, the same arithmetic); returns how many."""
    k = 0
    limited = not math.isnan(half_fov)
    for j in range(lm.shape[0]):
        b = (angle[j] - th + _PI) % _TWO_PI - _PI
        bearing[j] = b
        if not dist[j] <= max_range:
            continue
        if limited and not abs(b) <= half_fov:
            continue
        idx[k] = j
        k += 1
    if walls.shape[0] == 0 or k == 0:
        return k
    kept = 0
    for q in range(k):
        j = idx[q]
        dx = lm[j, 0] - x
        dy = lm[j, 1] - y
        blocked = False
        for m in range(walls.shape[0]):
            px = walls[m, 0] - x
            py = walls[m, 1] - y
            ex = walls[m, 2] - walls[m, 0]
            ey = walls[m, 3] - walls[m, 1]
            den = dx * ey - dy * ex
            s = (px * ey - py * ex) / den
            t = (px * dy - py * dx) / den
            if s >= 0.0 and s < 1.0 - 1e-9 and t >= 0.0 and t <= 1.0:
                blocked = True
                break
        if not blocked:
            idx[kept] = j
            kept += 1
    return kept


@kernel
def assemble_sightings(idx, dist, bearing, zr, zb, anonymous, out):  # pragma: no cover
    """The rows ``out`` (M, 3) of the sightings ``idx`` (M,): ``[j, max(dist[j] + zr, 0),
    wrap(bearing[j] + zb)]`` with the range and bearing noise ``zr``, ``zb`` (M,) [m, rad];
    ``anonymous``: sorted by bearing (stable) and every index -1."""
    m = idx.shape[0]
    for q in range(m):
        j = idx[q]
        r = dist[j] + zr[q]
        out[q, 0] = j
        out[q, 1] = r if (r >= 0.0 or r != r) else 0.0  # np.maximum(r, 0.0), NaN kept
        b = bearing[j] + zb[q]
        out[q, 2] = (b + _PI) % _TWO_PI - _PI
    if not anonymous:
        return
    for q in range(1, m):  # insertion sort by bearing: stable, as argsort(kind="stable")
        r0 = out[q, 0]
        r1 = out[q, 1]
        r2 = out[q, 2]
        p = q - 1
        while p >= 0 and out[p, 2] > r2:
            out[p + 1, 0] = out[p, 0]
            out[p + 1, 1] = out[p, 1]
            out[p + 1, 2] = out[p, 2]
            p -= 1
        out[p + 1, 0] = r0
        out[p + 1, 1] = r1
        out[p + 1, 2] = r2
    for q in range(m):
        out[q, 0] = -1.0


class BeaconSensor:
    """``read(pose, landmarks, rng) -> (M, 3)`` [index, range [m], bearing [rad]]."""

    def __init__(self, config: BeaconConfig | None = None, walls: np.ndarray | None = None):
        self.config = config if config is not None else BeaconConfig()
        self.walls = as_walls(np.zeros((0, 4)) if walls is None else walls)

    def read(self, pose: np.ndarray, landmarks: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Sightings from the true ``pose`` ``(x, y, theta)`` of ``landmarks (L, 2)`` [m]
        (compiled; the same rows and draws as :meth:`read_numpy`)."""
        cfg = self.config
        lm = landmarks
        if (type(lm) is not np.ndarray or lm.dtype != np.float64 or lm.ndim != 2
                or lm.shape[1] != 2):  # fmt: skip
            lm = np.asarray(landmarks, dtype=np.float64).reshape(-1, 2)
        if not lm.flags.c_contiguous:
            lm = np.ascontiguousarray(lm)
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        dx, dy = lm[:, 0] - x, lm[:, 1] - y
        dist = np.hypot(dx, dy)
        angle = np.arctan2(dy, dx)
        n = lm.shape[0]
        bearing, idx = np.empty(n), np.empty(n, dtype=np.int64)
        half_fov = cfg.fov / 2.0 if cfg.fov < 2.0 * math.pi else math.nan
        walls = self.walls if cfg.line_of_sight else _NO_WALLS
        k = visible_landmarks(lm, x, y, th, dist, angle, cfg.max_range, half_fov, walls,
                              bearing, idx)  # fmt: skip
        idx = idx[:k]
        if cfg.detect_prob < 1.0 and k:
            idx = idx[rng.random(k) < cfg.detect_prob]
        m = idx.shape[0]
        zr = rng.normal(0.0, cfg.range_std, m)
        zb = rng.normal(0.0, cfg.bearing_std, m)
        out = np.empty((m, 3))
        assemble_sightings(idx, dist, bearing, zr, zb, cfg.anonymous, out)
        return out

    def read_numpy(
        self, pose: np.ndarray, landmarks: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """:meth:`read` in numpy (its reference): the same rows from the same draws."""
        cfg = self.config
        lm = np.asarray(landmarks, dtype=np.float64).reshape(-1, 2)
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        dx, dy = lm[:, 0] - x, lm[:, 1] - y
        rng_true = np.hypot(dx, dy)
        bearing = (np.arctan2(dy, dx) - th + math.pi) % (2.0 * math.pi) - math.pi
        seen = rng_true <= cfg.max_range
        if cfg.fov < 2.0 * math.pi:
            seen &= np.abs(bearing) <= cfg.fov / 2.0
        idx = np.flatnonzero(seen)
        if cfg.line_of_sight and idx.size and self.walls.shape[0]:
            idx = idx[~segments_blocked(np.array((x, y)), lm[idx], self.walls)]
        if cfg.detect_prob < 1.0 and idx.size:
            idx = idx[rng.random(idx.size) < cfg.detect_prob]
        out = np.empty((idx.size, 3))
        out[:, 0] = idx
        out[:, 1] = np.maximum(rng_true[idx] + rng.normal(0.0, cfg.range_std, idx.size), 0.0)
        b = bearing[idx] + rng.normal(0.0, cfg.bearing_std, idx.size)
        out[:, 2] = (b + math.pi) % (2.0 * math.pi) - math.pi
        if cfg.anonymous:
            out = out[np.argsort(out[:, 2], kind="stable")]
            out[:, 0] = -1.0
        return out

"""Summaries of a weighted particle set: mean and covariance, heaviest cluster, the estimate rule.

- :func:`weighted_pose_stats`: weighted mean (circular mean heading) and covariance (heading
  deviations wrapped about the mean); compiled single passes
  (:mod:`~mobrob_gym.localisation.mcl_kernels`).
- :func:`heaviest_cluster`: a boolean mask of the particles in the heaviest mode: a weighted
  (x, y) histogram with cells of ``cell`` [m] over the map bounds, each cell's weight summed
  with its 8 neighbours, the best 3 x 3 block; inside it, a 12-bin (30 deg) heading histogram
  summed with both neighbours picks a 90 deg heading window.
- :func:`summarise`: THE RULE used by ``MonteCarloLocaliser.estimate()``: if the whole belief
  is tight (std along its major (x, y) axis <= ``cluster_radius`` [m] and heading std <=
  ``cluster_heading`` [rad]) it is unimodal and the pose is the weighted mean; otherwise the
  pose is the weighted mean of the heaviest cluster, so a multimodal belief still gives a pose
  on one of its modes (not between them). The covariance is always the weighted second moment
  of ALL particles about the returned pose, so it stays honest about the other modes. A
  non-finite mean or covariance (a NaN particle) is returned as it is (the localiser then
  reports the estimate invalid).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.localisation.mcl_kernels import pose_stats, second_moment, weighted_mean_pose

__all__ = ["heaviest_cluster", "summarise", "weighted_pose_stats"]

_HEADING_BINS = 12


def _mean_pose(particles: np.ndarray, w: np.ndarray) -> np.ndarray:
    out = np.empty(3)
    weighted_mean_pose(_f64(particles), _f64(w), out)
    return out


def _second_moment(particles: np.ndarray, w: np.ndarray, about: np.ndarray) -> np.ndarray:
    cov = np.empty((3, 3))
    second_moment(_f64(particles), _f64(w), _f64(about), cov)
    return cov


def _f64(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def weighted_pose_stats(
    particles: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Weighted mean pose (3,) (circular heading) and covariance (3, 3) of ``(N, 3)`` particles."""
    mean, cov = np.empty(3), np.empty((3, 3))
    pose_stats(_f64(particles), _f64(weights), mean, cov)
    return mean, cov


def heaviest_cluster(
    particles: np.ndarray,
    weights: np.ndarray,
    bounds: tuple[float, float, float, float],
    cell: float,
) -> np.ndarray:
    """Boolean mask (N,) of the particles in the heaviest mode (see the module docstring)."""
    xmin, ymin, xmax, ymax = bounds
    nx = max(1, math.ceil((xmax - xmin) / cell))
    ny = max(1, math.ceil((ymax - ymin) / cell))
    ix = np.clip(((particles[:, 0] - xmin) / cell).astype(np.int64), 0, nx - 1)
    iy = np.clip(((particles[:, 1] - ymin) / cell).astype(np.int64), 0, ny - 1)
    hist = np.zeros((ny + 2, nx + 2))
    hist[1:-1, 1:-1] = np.bincount(iy * nx + ix, weights=weights, minlength=nx * ny).reshape(ny, nx)
    rows = hist[:-2] + hist[1:-1] + hist[2:]  # separable 3 x 3 box sum
    box = rows[:, :-2] + rows[:, 1:-1] + rows[:, 2:]
    by, bx = divmod(int(np.argmax(box)), nx)
    members = (np.abs(ix - bx) <= 1) & (np.abs(iy - by) <= 1)
    th = particles[:, 2]
    two_pi = 2 * math.pi
    hb = (((th + math.pi) % two_pi) * (_HEADING_BINS / two_pi)).astype(np.int64)
    np.minimum(hb, _HEADING_BINS - 1, out=hb)
    hh = np.bincount(hb[members], weights=weights[members], minlength=_HEADING_BINS)
    ext = np.concatenate([hh[-1:], hh, hh[:1]])  # circular neighbours
    best = int(np.argmax(ext[:-2] + ext[1:-1] + ext[2:]))
    centre = -math.pi + (best + 0.5) * (two_pi / _HEADING_BINS)
    in_window = np.abs((th - centre + math.pi) % two_pi - math.pi) <= 1.5 * (two_pi / _HEADING_BINS)
    mask = members & in_window
    return mask if mask.any() else members


def summarise(
    particles: np.ndarray,
    weights: np.ndarray,
    bounds: tuple[float, float, float, float],
    cluster_radius: float,
    cluster_heading: float,
) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(pose, cov, multimodal)`` by the rule in the module docstring."""
    w = np.asarray(weights, dtype=np.float64)
    mean, cov = weighted_pose_stats(particles, w)
    if not (np.isfinite(mean).all() and np.isfinite(cov).all()):
        return mean, cov, False  # a non-finite particle or weight: no cluster to look for
    a, b, c = float(cov[0, 0]), float(cov[0, 1]), float(cov[1, 1])
    major_var = 0.5 * (a + c) + math.sqrt(0.25 * (a - c) ** 2 + b * b)  # larger eigenvalue
    if major_var <= cluster_radius**2 and cov[2, 2] <= cluster_heading**2:
        return mean, cov, False
    mask = heaviest_cluster(particles, w, bounds, cluster_radius)
    if w[mask].sum() <= 0.0:
        return mean, cov, False
    pose = _mean_pose(particles[mask], w[mask])
    return pose, _second_moment(particles, w, pose), True

"""MCL's estimate: the single pose and covariance that summarise the weighted particles.

:class:`ParticleSummary` is a base class of
:class:`~mobrob_gym.localisation.mcl.MonteCarloLocaliser` (which provides ``config``, ``_p``,
``_w``, ``_ess``, ``_degenerate``, ``_estimate`` and the map's bounds). The rule is
``belief.summarise``'s (``docs/theory.md`` 5.7): the weighted mean and covariance of all
particles; when the belief is spread (the major (x, y) std above ``cluster_radius`` or the
heading std above ``cluster_heading``) the mean of the heaviest cluster, with the second
moment of all particles about it. It runs in at most two compiled calls
(:func:`~mobrob_gym.localisation.mcl_kernels.pose_stats`, then for a multimodal belief
:func:`~mobrob_gym.localisation.mcl_kernels.cluster_summary`), the same floats as
``belief.summarise``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.localisation.base import Estimate
from mobrob_gym.localisation.mcl_kernels import cluster_summary, pose_stats

__all__ = ["ParticleSummary"]


class ParticleSummary:
    """``estimate()`` of a particle filter's weighted set (see the module docstring)."""

    def estimate(self: Any) -> Estimate:
        """The belief's pose, covariance and ESS / N (copies; invalid before ``reset`` or
        when degenerate), computed once per weighting and kept."""
        if self._p is None:
            return Estimate(np.zeros(3), np.zeros((3, 3)), 0.0, False)
        if self._estimate is None:
            pose, cov = self._summary()
            self._estimate = self._estimate_of(pose, cov)
        e = self._estimate
        return Estimate(e.pose.copy(), e.cov.copy(), e.ess_fraction, e.valid)

    def _estimate_of(self: Any, pose: np.ndarray, cov: np.ndarray) -> Estimate:
        """The :class:`Estimate` of the summary ``pose``, ``cov`` (invalid when degenerate or
        not finite)."""
        valid = (
            not self._degenerate
            and all(map(math.isfinite, pose.tolist()))
            and all(map(math.isfinite, cov.ravel().tolist()))
        )
        return Estimate(pose, cov, self._ess / self._p.shape[0], bool(valid))

    def _summary(self: Any) -> tuple[np.ndarray, np.ndarray]:
        """``belief.summarise(particles, weights, bounds, cluster_radius, cluster_heading)``'s
        pose and covariance, the same floats, in at most two compiled calls
        (:func:`~mobrob_gym.localisation.mcl_kernels.pose_stats`, then for a multimodal belief
        :func:`~mobrob_gym.localisation.mcl_kernels.cluster_summary`); the unimodal test in
        Python, as ``summarise`` writes it."""
        p, w = self._p, self._w
        if p.dtype != np.float64 or not p.flags.c_contiguous:
            p = np.ascontiguousarray(p, dtype=np.float64)
        mean, cov = np.empty(3), np.empty((3, 3))
        pose_stats(p, w, mean, cov)
        return self._summary_after_stats(p, w, mean, cov)

    def _summary_after_stats(
        self: Any, p: np.ndarray, w: np.ndarray, mean: np.ndarray, cov: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_summary` from ``pose_stats``'s ``mean`` and ``cov`` of ``p``, ``w`` on."""
        cfg = self.config
        if not (all(map(math.isfinite, mean.tolist()))
                and all(map(math.isfinite, cov.ravel().tolist()))):  # fmt: skip
            return mean, cov
        a, b, c = float(cov[0, 0]), float(cov[0, 1]), float(cov[1, 1])
        major_var = 0.5 * (a + c) + math.sqrt(0.25 * (a - c) ** 2 + b * b)
        if major_var <= cfg.cluster_radius**2 and cov[2, 2] <= cfg.cluster_heading**2:
            return mean, cov
        return self._cluster_summary(p, w, mean, cov)

    def _cluster_summary(
        self: Any, p: np.ndarray, w: np.ndarray, mean: np.ndarray, cov: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The heaviest cluster's ``mean`` and ``cov`` of a multimodal ``p``, ``w``, in place
        (:func:`~mobrob_gym.localisation.mcl_kernels.cluster_summary`)."""
        cfg = self.config
        xmin, ymin, xmax, ymax = self._bounds()
        cell = cfg.cluster_radius  # heaviest_cluster's grid
        nx = max(1, math.ceil((xmax - xmin) / cell))
        ny = max(1, math.ceil((ymax - ymin) / cell))
        cluster_summary(p, w, xmin, ymin, nx, ny, cell, mean, cov)
        return mean, cov

    def _bounds(self: Any) -> tuple[float, float, float, float]:
        if self._map_bounds is not None:
            return self._map_bounds
        lo, hi = self._p[:, :2].min(axis=0), self._p[:, :2].max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]) + 1e-9, float(hi[1]) + 1e-9)

"""Augmented MCL's injected particles: poses over the map's free space, and a global start's
local re-spread about the belief.

:class:`Injection` is a base class of
:class:`~mobrob_gym.localisation.mcl.MonteCarloLocaliser` (which provides the state: ``config``,
``map``, ``rng``, ``_p``, ``_w``, the sampler and the pools). At a resampling that injects
``k`` of ``n`` particles, :meth:`Injection._injection` gives the ``k`` distinct slots of the
resampled set to replace and the ``k`` poses to put there:

- **Over the map** (Thrun et al., *Probabilistic Robotics*, table 8.3): poses uniform over the
  free space (``map.free_space_sample``, or the faster
  :class:`~mobrob_gym.localisation.free_space.FreeSpaceSampler`) with a uniform heading, served
  from a pool of ``config.injection_pool`` drawn at once (i.i.d.: the same distribution as one
  draw per pose). The slots: a uniformly random ``k``-subset of ``range(n)``, by Floyd's
  algorithm on a pool of ``config.slot_pool`` uniforms, or ``resampling.distinct_indexes``.
- **About the belief, after a global start** (``config.global_respread`` > 0): a share
  ``round(global_respread k)`` of the ``k`` poses is drawn from the weighted particles (the
  posterior the resampling draws from) plus Gaussian noise of std
  ``(respread_xy, respread_xy, respread_heading)`` [m, m, rad], the rest over the map as
  above. This is a local re-spread in the sense of the regularised particle filter's kernel
  draw (Musso, Oudjane and Le Gland 2001) and of Ueda et al.'s expansion resetting (IROS
  2004), sized by augmented MCL's own fit deficit: the count is its
  ``round(max(0, 1 - w_fast / w_slow) N)``. What it fixes: the cloud that wins a global start
  has collapsed onto the few of the spread particles nearest the truth, 0.1-0.25 m off on the
  v1 rooms benchmark and as narrow as a tracking cloud (sd ~0.03 m); the motion noise alone
  took 10-20 s to walk it onto the truth, and meanwhile its 95 % ellipse held the truth on
  0.65 of the steps (``docs/theory.md`` 5.10). The local draws put particles where the scan
  can tell they fit better. It runs from a global :meth:`reset` to the next reset; a tracking
  start (and so a kidnapping, which starts as one) re-spreads only with
  ``config.loss_respread`` > 0, from its first resampling that injects at least that share
  of the particles (it counts itself lost) to the next reset; otherwise its draws are
  unchanged.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle
from mobrob_gym.localisation.mcl_kernels import floyd_subset
from mobrob_gym.localisation.resampling import distinct_indexes

__all__ = ["Injection"]


class Injection:
    """Augmented MCL's injection draws (see the module docstring); ``_respreading`` is True
    from a global start, or a tracking filter's loss (``loss_respread``), to the next reset
    (the localiser sets it in ``reset`` and ``resample_if_due``)."""

    _respreading: bool = False

    def _uniform_free(self: Any, n: int) -> np.ndarray:
        """``n`` poses (n, 3) uniform over the map's free space, heading uniform in [-pi, pi)."""
        if self.map is None:
            raise ValueError("mcl: global mode and recovery need a map with free space")
        clearance = self.config.free_space_clearance
        try:
            if self._sampler is not None:
                xy = self._sampler.sample(self.rng, n)
            else:
                xy = np.asarray(self.map.free_space_sample(self.rng, n, clearance), np.float64)
        except ValueError as err:
            raise ValueError(
                f"mcl: cannot draw {n} poses in the map's free space (clearance "
                f"{clearance} [m]): {err}"
            ) from err
        if xy.shape != (n, 2) or not np.all(np.isfinite(xy)):
            raise ValueError(
                f"mcl: the map has no usable free space for global localisation (asked for "
                f"{n} points with clearance {clearance} [m], got shape {xy.shape})"
            )
        th = self.rng.uniform(-math.pi, math.pi, n)
        return np.column_stack([xy, th])

    def _injected_poses(self: Any, n: int) -> np.ndarray:
        """``n`` poses uniform over the free space for augmented-MCL injection, served from a
        pool of ``config.injection_pool`` drawn at once (i.i.d., so distributed as if each
        were drawn when needed; one draw of free-space points costs about as much for 64 as
        for one); refilled when it runs short, emptied at ``reset``."""
        if self._pool.shape[0] - self._pool_next < n:
            try:
                self._pool = self._uniform_free(max(n, self.config.injection_pool))
            except ValueError:  # too little free space for a pool's draw budget: just n
                self._pool = self._uniform_free(n)
            self._pool_next = 0
        i = self._pool_next
        self._pool_next = i + n
        return self._pool[i : i + n]

    def _injection(self: Any, n: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Augmented MCL's injection into a resampled set of ``n``: the distinct slots (k,)
        to replace, a uniformly random k-subset of ``range(n)`` (with ``config.slot_pool`` >
        0 by :func:`~mobrob_gym.localisation.mcl_kernels.floyd_subset` on ``k`` uniforms of
        a pool of that many drawn at once, refilled when short, emptied at ``reset``; else
        ``resampling.distinct_indexes``), and the ``k`` poses (k, 3) to put there: over the
        map (:meth:`_injected_poses`), except that after a global start a share
        ``global_respread`` of them is re-spread about the belief (:meth:`_respread_poses`,
        drawn after the slots; the rows come first)."""
        k_local = int(self.config.global_respread * k + 0.5) if self._respreading else 0
        rows = self._injected_poses(k - k_local)
        size = self.config.slot_pool
        if size == 0:
            slots = distinct_indexes(self.rng, n, k)
        else:
            i = self._slot_next
            if self._slot_u.shape[0] - i < k:
                self._slot_u, i = self.rng.random(max(k, size)), 0
            self._slot_next = i + k
            slots = np.empty(k, dtype=np.int64)
            floyd_subset(self._slot_u[i : i + k], n, slots)
        if k_local:
            rows = np.concatenate([self._respread_poses(k_local), rows])
        return slots, rows

    def _respread_poses(self: Any, k: int) -> np.ndarray:
        """``k`` poses (k, 3) about the current weighted belief: each a particle drawn with
        probability its weight (``k`` uniforms on the cumulative weights), plus Gaussian
        noise of std ``respread_xy`` [m] on x and y and ``respread_heading`` [rad] on the
        heading (wrapped)."""
        cfg = self.config
        cum = np.cumsum(self._w)
        pick = np.searchsorted(cum, self.rng.random(k) * cum[-1], side="right")
        np.minimum(pick, cum.shape[0] - 1, out=pick)  # a uniform of exactly the total
        std = np.array([cfg.respread_xy, cfg.respread_xy, cfg.respread_heading])
        poses = self._p[pick] + self.rng.standard_normal((k, 3)) * std
        poses[:, 2] = wrap_angle(poses[:, 2])
        return poses

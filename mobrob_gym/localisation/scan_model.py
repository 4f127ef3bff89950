"""Fast range-scan log-likelihood of many particles through a :class:`LikelihoodField`.

For particles ``(N, 3)`` and one scan ``ranges (B,)`` at ``beam_angles (B,)`` [rad] (robot
frame, scanner at the robot's reference point), the log-likelihood of particle ``i`` is the sum
over the used beams ``b`` of the field's table at the beam's end point::

    ex = x + cos(th) * r_b cos(a_b) - sin(th) * r_b sin(a_b)
    ey = y + sin(th) * r_b cos(a_b) + cos(th) * r_b sin(a_b)

Used beams: finite readings with ``0 <= r < max_range`` (max-range readings carry no end point
and are skipped, as ROS AMCL's likelihood-field model does), thinned to at most ``max_beams``
evenly spaced beams (0: all).

How it is fast (N=300, B=16 in a few tens of microseconds): the end points in grid units of all
particles and beams come out of one float32 matrix product ``[px, py, cos, sin] (N, 4) @ M (4,
2B)``, with ``M`` built from the per-beam ``r cos a`` and ``r sin a`` (no trigonometry on an
``(N, B)`` array); truncation to int32 gives cell indices; ``iy * nx + ix`` indexes one flat
float32 table with ``np.take(..., mode="clip")``; every step writes into preallocated buffers
(``out=``). The grid's margin is ``max_range`` plus two cells, so the end points of every
particle inside the map bounds fall on the grid and need no clipping; ``mode="clip"`` only keeps
the lookups of particles far outside the bounds (or non-finite) inside the table, where they
read some wrong but finite cell (such particles see the walls at the wrong distances anyway).
"""

from __future__ import annotations

import numpy as np

from mobrob_gym.localisation.likelihood_field import LikelihoodField

__all__ = ["ScanLikelihood"]


class ScanLikelihood:
    """Per-particle scan log-likelihood ``(N,)`` through a likelihood field (see module doc)."""

    def __init__(
        self,
        field: LikelihoodField,
        beam_angles: np.ndarray,
        max_range: float,
        max_beams: int = 0,
        capacity: int = 1024,
    ) -> None:
        angles = np.asarray(beam_angles, dtype=np.float64).ravel()
        if angles.size == 0 or not np.all(np.isfinite(angles)):
            raise ValueError("beam_angles must be a non-empty finite (B,) array [rad]")
        self.field = field
        self.n_beams = angles.size
        self.max_range = float(max_range)
        if max_beams and max_beams < angles.size:
            self.beam_subset = np.unique(
                np.linspace(0, angles.size - 1, int(max_beams)).round().astype(np.int64)
            )
        else:
            self.beam_subset = np.arange(angles.size)
        self._subsampled = self.beam_subset.size < angles.size
        res = field.resolution
        self._inv_res = 1.0 / res
        c, s = np.cos(angles[self.beam_subset]), np.sin(angles[self.beam_subset])
        self._rot = np.column_stack([c, -s, s, c]) / res
        self._templates: dict[int, np.ndarray] = {}
        x0, y0 = field.origin
        self._x0, self._y0 = x0, y0
        self._ones = np.ones(self.beam_subset.size, dtype=np.float32)
        self._nx = int(field.shape[1])
        self._table = field.log_table
        self.n_used = 0
        self._alloc(capacity)

    def _alloc(self, capacity: int) -> None:
        b = self.beam_subset.size
        self._capacity = capacity
        # rows: x, y [m], cos(th), sin(th), 1 (multiplies the grid-origin offset column of M)
        self._a = np.empty((5, capacity), dtype=np.float32)
        self._a[4] = 1.0
        # flat buffers, reshaped per call, so every view is C-contiguous (BLAS-friendly)
        self._g = np.empty(2 * b * capacity, dtype=np.float32)
        self._gi = np.empty(2 * b * capacity, dtype=np.int64)
        self._vals = np.empty(b * capacity, dtype=np.float32)

    def _matrix(self, b: int) -> np.ndarray:
        """The (2b, 5) float32 matrix for ``b`` beams, constant columns filled in (cached)."""
        m = self._templates.get(b)
        if m is None:
            inv = self._inv_res
            m = np.zeros((2 * b, 5), dtype=np.float32)
            m[:b, 0] = inv
            m[b:, 1] = inv
            m[:b, 4] = -self._x0 * inv
            m[b:, 4] = -self._y0 * inv
            self._templates[b] = m
        return m

    def used_beams(self, ranges: np.ndarray) -> np.ndarray:
        """Indexes (into the full scan) of the beams that carry an end point."""
        r = np.asarray(ranges, dtype=np.float64)[self.beam_subset]
        return self.beam_subset[(r >= 0.0) & (r < self.max_range)]

    def __call__(self, particles: np.ndarray, ranges: np.ndarray) -> np.ndarray:
        """Log-likelihood ``(N,)`` of the scan for each particle ``(N, 3)`` (float32).

        Sets ``self.n_used``, the number of beams that carried an end point (0: all zeros).
        """
        r = np.asarray(ranges, dtype=np.float64)
        if r.shape != (self.n_beams,):
            raise ValueError(f"ranges must have shape ({self.n_beams},), got {r.shape}")
        if self._subsampled:
            r = r[self.beam_subset]
        ok = (r >= 0.0) & (r < self.max_range)  # False for NaN and inf too
        b = np.count_nonzero(ok)
        self.n_used = int(b)
        n = particles.shape[0]
        if b == 0:
            return np.zeros(n, dtype=np.float32)
        if n > self._capacity:
            self._alloc(max(n, 2 * self._capacity))
        # per beam [r cos a, -r sin a, r sin a, r cos a] / resolution
        q = r[:, None] * self._rot
        if b < r.size:
            q = q[ok]
        m = self._matrix(b)
        m.reshape(2, b, 5)[:, :, 2:4] = q.reshape(b, 2, 2).transpose(1, 0, 2)
        a = self._a[:, :n]
        np.copyto(a[:3], particles.T, casting="same_kind")
        np.sin(a[2], out=a[3])
        np.cos(a[2], out=a[2])
        g = self._g[: 2 * b * n].reshape(2 * b, n)
        np.matmul(m, a, out=g)  # rows :b grid x, rows b: grid y of every end point
        gi = self._gi[: 2 * b * n].reshape(2 * b, n)
        np.copyto(gi, g, casting="unsafe")  # truncation == floor on the (non-negative) grid
        flat = gi[b:]
        flat *= self._nx
        flat += gi[:b]
        vals = self._vals[: b * n].reshape(b, n)
        np.take(self._table, flat, out=vals, mode="clip")
        return self._ones[:b] @ vals

"""Fast range-scan log-likelihood of many particles through a :class:`LikelihoodField`.

For particles ``(N, 3)`` and one scan ``ranges (B,)`` at ``beam_angles (B,)`` [rad] (robot
frame, scanner at the robot's reference point), the log-likelihood of particle ``i`` is the sum
over the used beams ``b`` of the field's table at the beam's end point::

    ex = x + cos(th) * r_b cos(a_b) - sin(th) * r_b sin(a_b)
    ey = y + sin(th) * r_b cos(a_b) + cos(th) * r_b sin(a_b)

Used beams: finite readings with ``0 <= r < max_range`` (max-range readings carry no end point
and are skipped, as ROS AMCL's likelihood-field model does), thinned to at most ``max_beams``
evenly spaced beams (0: all).

**Beam skipping** (``beam_skip``, ROS AMCL's ``do_beamskip``): a beam whose end point lies
within ``skip_distance`` [m] of a mapped wall for no more than a fraction ``threshold`` of the
particles is one that most particles disagree with (a person, unmapped clutter in front of
it), and it is left out of every particle's sum. If that would leave out at least a fraction
``error_threshold`` of the beams with a return, the filter has probably lost track rather
than met clutter, and all beams are used. As in AMCL, beams are skipped only while the
filter has converged: the owner (MCL) sets ``skipping`` False while the particles are spread
(a global start, a kidnapping), when the few beams most particles agree with say little and
the true pose would never win.

How it is fast: the per-beam end points in the robot frame ``(r_b cos a_b, r_b sin a_b)`` are
computed once per scan, then one compiled pass
(:func:`mobrob_gym.localisation.mcl_kernels.scan_loglik`) takes one sine and cosine per particle,
the end points' grid cells (truncated grid coordinates, each clamped into the grid, like
``LikelihoodField.cell_index``) and sums the flat float32 table in float64. An end point off the
grid (a particle far outside the map's bounds, or a non-finite one) reads a border cell: some
wrong but finite value (such particles see the walls at the wrong distances anyway).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.localisation.likelihood_field import LikelihoodField
from mobrob_gym.localisation.mcl_kernels import (
    ScanTables,
    beam_skip_table,
    converged_count,
    scan_loglik_ranges,
)

__all__ = ["ScanLikelihood", "beam_skip_mask", "converged", "explained_fit"]


def explained_fit(
    fraction: float,
    z_hit: float,
    z_rand: float,
    sigma_hit: float,
    max_range: float,
    beam_exponent: float = 1.0,
) -> float:
    """The mean per-beam log-likelihood (the likelihood field's, tempered by
    ``beam_exponent``) of a scan of which ``fraction`` [-] of the beams end on a mapped wall
    (distance 0: ``z_hit / (sigma_hit sqrt(2 pi)) + z_rand / max_range``) and the rest far
    from every wall (the floor ``z_rand / max_range``): the scan fit of a localised robot
    that sees that share of its beams explained by the map, which MCL seeds augmented MCL's
    long-term average with at a global start (``MclConfig.global_fit_fraction``).
    ``sigma_hit`` and ``max_range`` in [m]."""
    floor = z_rand / max_range
    hit = beam_exponent * math.log(z_hit / (sigma_hit * math.sqrt(2.0 * math.pi)) + floor)
    miss = beam_exponent * math.log(floor)
    return fraction * hit + (1.0 - fraction) * miss


def converged(particles: np.ndarray, distance: float, fraction: float = 1.0) -> bool:
    """AMCL's convergence test (``pf_update_converged``), robust to a few outliers: True when
    at least ``fraction`` of the particles ``(N, 3)`` lie within ``distance`` [m] of the
    particles' median along each axis (AMCL: every particle, of the mean). ``distance`` 0:
    always True (beam skipping whatever the belief). Compiled
    (:func:`~mobrob_gym.localisation.mcl_kernels.converged_count`; the numpy expression it
    replaced is the reference in ``tests/localisation/test_beam_skip.py``)."""
    if distance <= 0.0:
        return True
    p = particles
    if type(p) is not np.ndarray or p.dtype != np.float64 or not p.flags.c_contiguous:
        p = np.ascontiguousarray(p, dtype=np.float64)
    n = p.shape[0]
    return bool(converged_count(p, float(distance)) >= fraction * n)


def beam_skip_mask(
    distance: np.ndarray, skip_distance: float, threshold: float, error_threshold: float
) -> np.ndarray:
    """Which beams to use ``(b,)`` bool, from the end points' wall distances ``(N, b)`` [m]
    of N particles (AMCL's ``LikelihoodFieldModelProb``): beam ``j`` is used when more than
    a fraction ``threshold`` of the particles put its end point within ``skip_distance`` [m]
    of a wall; if at least a fraction ``error_threshold`` of the beams would be skipped, all
    are used (the belief, not the world, is what is wrong)."""
    b = distance.shape[1]
    if b == 0:
        return np.zeros(0, dtype=bool)
    used = (distance < skip_distance).mean(axis=0) > threshold
    if b - int(used.sum()) >= error_threshold * b:
        return np.ones(b, dtype=bool)
    return used


class ScanLikelihood:
    """Per-particle scan log-likelihood ``(N,)`` through a likelihood field (see module doc).

    ``capacity``: particles the output buffer holds before it grows (it grows on demand).
    ``tables``: the :class:`~mobrob_gym.localisation.mcl_kernels.ScanTables` its kernels read.
    """

    def __init__(
        self,
        field: LikelihoodField,
        beam_angles: np.ndarray,
        max_range: float,
        max_beams: int = 0,
        capacity: int = 1024,
        beam_skip: tuple[float, float, float] | None = None,
    ) -> None:
        angles = np.asarray(beam_angles, dtype=np.float64).ravel()
        if angles.size == 0 or not np.all(np.isfinite(angles)):
            raise ValueError("beam_angles must be a non-empty finite (B,) array [rad]")
        self.field = field
        self.n_beams = angles.size
        self._shape = (self.n_beams,)
        self.max_range = float(max_range)
        if max_beams and max_beams < angles.size:
            self.beam_subset = np.unique(
                np.linspace(0, angles.size - 1, int(max_beams)).round().astype(np.int64)
            )
        else:
            self.beam_subset = np.arange(angles.size)
        self._subsampled = self.beam_subset.size < angles.size
        cos_b = np.cos(angles[self.beam_subset])
        x0, y0 = (float(v) for v in field.origin)
        ny, nx = (int(v) for v in field.shape)
        self.n_used = 0
        self._out = np.empty(max(1, int(capacity)))
        self.tables = ScanTables(
            cos_b, np.sin(angles[self.beam_subset]), self.max_range, np.empty(cos_b.size),
            np.empty(cos_b.size), x0, y0, 1.0 / float(field.resolution), nx, ny,
            np.ascontiguousarray(field.log_table, dtype=np.float32),
        )  # fmt: skip
        self._args = tuple(self.tables)  # what the kernel gets (see mcl_kernels.ScanTables)
        # (skip_distance [m], threshold [-], error_threshold [-]) or None: no beam skipping
        self.beam_skip = None if beam_skip is None else tuple(float(v) for v in beam_skip)
        self._distance = np.ascontiguousarray(field.distance, dtype=np.float64).reshape(-1)
        self._table = np.empty((max(1, int(capacity)), self.beam_subset.size))  # per beam
        self._used = np.empty(self.beam_subset.size, dtype=np.bool_)
        self.n_skipped = 0  # beams left out by beam skipping at the last call
        self.skipping = True  # with beam_skip: skip now (MCL turns it off while not converged)

    def used_beams(self, ranges: np.ndarray) -> np.ndarray:
        """Indexes (into the full scan) of the beams that carry an end point."""
        r = np.asarray(ranges, dtype=np.float64)[self.beam_subset]
        return self.beam_subset[(r >= 0.0) & (r < self.max_range)]

    def __call__(self, particles: np.ndarray, ranges: np.ndarray) -> np.ndarray:
        """Log-likelihood ``(N,)`` (float64) of the scan for each particle ``(N, 3)``.

        Sets ``self.n_used``, the number of beams that carried an end point (0: all zeros).
        The result is a view of a buffer that the next call overwrites: copy it to keep it.
        """
        r = self.prepared(ranges)
        p = np.ascontiguousarray(particles, dtype=np.float64)
        n = p.shape[0]
        if n > self._out.shape[0]:
            self._out = np.empty(max(n, 2 * self._out.shape[0]))
        out = self._out[:n]
        if self.beam_skip is not None and self.skipping:
            out[:] = self._skip_sum(p, r)
            return out
        self.n_skipped = 0
        self.n_used = scan_loglik_ranges(p, r, self._args, out)
        return out

    def _skip_sum(self, p: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The beam-skipped sum ``(N,)``: :meth:`per_beam` and :func:`beam_skip_mask` in one
        compiled pass (:func:`~mobrob_gym.localisation.mcl_kernels.beam_skip_table`, the
        same floats; the heading's cosine and sine from numpy, as there), then numpy's own
        row sum over the used beams (the reference's summation order)."""
        n = p.shape[0]
        if self._table.shape[0] < n:
            self._table = np.empty((max(n, 2 * self._table.shape[0]), self.beam_subset.size))
        table = self._table[:n]
        th = p[:, 2]
        nb, n_used = beam_skip_table(p, np.cos(th), np.sin(th), r, self._args,
                                     self._distance, self.beam_skip, table, self._used)  # fmt: skip
        self.n_used = n_used
        self.n_skipped = nb - n_used
        return table[:, :nb][:, self._used[:nb]].sum(axis=1)

    def per_beam(self, particles: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The table's value ``(N, b)`` and the distance to the nearest wall ``(N, b)`` [m]
        at each particle's end point of each of the ``b`` beams of ``r`` (prepared) with a
        return (the cells as :func:`~mobrob_gym.localisation.mcl_kernels.beam_sum` finds
        them)."""
        t = self.tables
        ok = (r >= 0.0) & (r < t.max_range)
        bx, by = r[ok] * t.cos_b[ok], r[ok] * t.sin_b[ok]
        p = particles
        c, s = np.cos(p[:, 2:3]), np.sin(p[:, 2:3])
        gx = (p[:, 0:1] - t.x0) * t.inv_res + (c * bx - s * by) * t.inv_res
        gy = (p[:, 1:2] - t.y0) * t.inv_res + (s * bx + c * by) * t.inv_res
        ix = np.clip(np.nan_to_num(gx, nan=0.0), 0.0, t.nx - 1.0).astype(np.int64)
        iy = np.clip(np.nan_to_num(gy, nan=0.0), 0.0, t.ny - 1.0).astype(np.int64)
        cells = iy * t.nx + ix
        return t.table[cells].astype(np.float64), self.field.distance.reshape(-1)[cells]

    def prepared(self, ranges: np.ndarray) -> np.ndarray:
        """``ranges`` (B,) checked, thinned to the beam subset, contiguous float64: the ``r``
        of :func:`~mobrob_gym.localisation.mcl_kernels.scan_loglik_ranges`."""
        if (  # the scanner's own output: nothing to convert
            type(ranges) is np.ndarray and ranges.dtype == np.float64 and not self._subsampled
            and ranges.shape == self._shape and ranges.flags.c_contiguous
        ):  # fmt: skip
            return ranges
        r = np.asarray(ranges, dtype=np.float64)
        if r.shape != (self.n_beams,):
            raise ValueError(f"ranges must have shape ({self.n_beams},), got {r.shape}")
        if self._subsampled:
            r = r[self.beam_subset]
        return np.ascontiguousarray(r)

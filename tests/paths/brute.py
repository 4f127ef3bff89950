"""Brute-force reference projection for the tests: nearest point on a dense polyline."""

from __future__ import annotations

import numpy as np

from mobrob_gym.paths import Path


def brute_project(path: Path, points: np.ndarray, ds: float = 0.02) -> tuple[np.ndarray, ...]:
    """``(s, distance, side)`` of the nearest point of ``path``'s dense centre-line polyline
    (samples ``ds`` [m] apart, corners included) to each of ``points`` (M, 2), vectorised.

    The polyline lies within ``kappa ds^2 / 8`` of the curve (5e-5 m for ``kappa = 1``,
    ``ds = 0.02``), so its distances are the exact ones to well under 1 mm. ``side`` is +1
    where the point is on the left of the nearest chord, else -1.
    """
    s, q = path.sample(ds)
    ax, ay = q[:-1, 0], q[:-1, 1]
    dx, dy = np.diff(q[:, 0]), np.diff(q[:, 1])
    len2 = dx * dx + dy * dy
    seg_s, seg_len = s[:-1], np.diff(s)
    m = len(points)
    best, best_s, side = np.empty(m), np.empty(m), np.empty(m)
    step = max(1, 2_000_000 // len(ax))
    for c0 in range(0, m, step):
        px = points[c0 : c0 + step, 0:1]
        py = points[c0 : c0 + step, 1:2]
        ex, ey = px - ax, py - ay
        t = np.clip((ex * dx + ey * dy) / len2, 0.0, 1.0)
        fx, fy = ex - t * dx, ey - t * dy
        d2 = fx * fx + fy * fy
        j = d2.argmin(axis=1)
        r = np.arange(len(j))
        best[c0 : c0 + step] = d2[r, j]
        best_s[c0 : c0 + step] = seg_s[j] + t[r, j] * seg_len[j]
        side[c0 : c0 + step] = np.where(dx[j] * fy[r, j] - dy[j] * fx[r, j] >= 0, 1.0, -1.0)
    return best_s, np.sqrt(best), side

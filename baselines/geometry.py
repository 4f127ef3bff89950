"""Batched polyline geometry in the robot frame: the path the controllers see, arc length,
interpolation, projection and curvature.

Every function works on a batch of ``n`` polylines of ``M`` points, ``(n, M, 2)`` float64, in
the estimated robot frame (x forward, y left, [m]); no Python loop over rows or points.

:func:`local_path` builds the polyline a controller follows from the decoded observation: a
point ``behind`` [m] before the robot's projection on the path, the projection itself (the foot
point, exact from the cross-track and heading errors) and the ``path_ahead`` points. Its arc
length is measured from the foot point: ``s = 0`` at the robot's projection, ``s < 0`` behind.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "LocalPath",
    "curvature_ahead",
    "interpolate",
    "local_path",
    "project",
    "vertex_curvature",
]

_EPS = 1e-9


class LocalPath:
    """A batch of polylines with cumulative arc length (``s = 0`` at the robot's foot point).

    Attributes:
        points: ``(n, M, 2)`` vertices [m], robot frame.
        seg: ``(n, M - 1, 2)`` segment vectors [m]; ``seg_len`` ``(n, M - 1)`` their lengths.
        tangent: ``(n, M - 1)`` heading [rad] of each segment; a zero-length segment takes
            that of the last real one before it (or of the first real one).
        s: ``(n, M)`` arc length of each vertex [m], non-decreasing along a row.
        end: ``(n,)`` arc length of the last vertex [m] (how far ahead the path is known).
    """

    __slots__ = ("end", "points", "s", "seg", "seg_len", "tangent")

    def __init__(self, points: np.ndarray, s_origin_index: int = 0) -> None:
        self.points = points
        self.seg = seg = points[:, 1:] - points[:, :-1]
        self.seg_len = np.hypot(seg[..., 0], seg[..., 1])
        n, m1 = self.seg_len.shape
        cum = np.zeros((n, m1 + 1))
        np.cumsum(self.seg_len, axis=1, out=cum[:, 1:])
        self.s = cum - cum[:, s_origin_index : s_origin_index + 1]
        self.end = self.s[:, -1]
        heading = np.arctan2(seg[..., 1], seg[..., 0])
        ok = self.seg_len > _EPS
        last_ok = np.maximum.accumulate(np.where(ok, np.arange(m1), -1), axis=1)
        if (last_ok < 0).any():
            last_ok = np.where(last_ok < 0, np.argmax(ok, axis=1)[:, None], last_ok)
        self.tangent = np.take_along_axis(heading, last_ok, axis=1)


def local_path(fields: dict[str, np.ndarray], behind: float) -> LocalPath:
    """The polyline ``[behind point, foot point, path_ahead...]`` of decoded batch ``fields``.

    The foot point (the robot's projection on the path) is ``-cte * n`` with ``n`` the path's
    left normal ``(-sin he, cos he)``, ``cte`` the cross-track error [m] (> 0: robot left) and
    ``he`` the heading error [rad] (path heading relative to the robot). The behind point lies
    ``behind`` [m] before it along the path tangent.
    """
    cte = fields["cross_track_error"]
    he = fields["heading_error"]
    c, s = np.cos(he), np.sin(he)
    ahead = fields["path_ahead"]
    pts = np.empty((ahead.shape[0], ahead.shape[1] + 2, 2))
    pts[:, 0, 0] = cte * s - behind * c
    pts[:, 0, 1] = -cte * c - behind * s
    pts[:, 1, 0] = cte * s
    pts[:, 1, 1] = -cte * c
    pts[:, 2:] = ahead
    return LocalPath(pts, s_origin_index=1)


def interpolate(path: LocalPath, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(n, 2)`` [m] and tangent headings ``(n,)`` [rad] at arc lengths ``s (n,)`` [m].

    ``s`` is clipped to the known part of the path; zero-length segments (repeated points at
    the end of an open path) are skipped over.
    """
    n, m = path.s.shape
    rows = np.arange(n)
    s = np.minimum(np.maximum(s, path.s[:, 0]), path.end)
    idx = np.minimum((path.s[:, 1:-1] <= s[:, None]).sum(axis=1), m - 2)
    length = path.seg_len[rows, idx]
    t = np.minimum(np.maximum((s - path.s[rows, idx]) / np.maximum(length, _EPS), 0.0), 1.0)
    point = path.points[rows, idx] + t[:, None] * path.seg[rows, idx]
    return point, path.tangent[rows, idx]


def project(path: LocalPath, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest point of each polyline to ``p (n, 2)`` [m].

    Returns ``(s (n,), foot (n, 2), offset (n,))``: arc length [m] of the nearest point, the
    point itself, and the signed distance [m] of ``p`` from the path (> 0: ``p`` on the left).
    """
    a = path.points[:, :-1]
    ab = path.seg
    ap = p[:, None, :] - a
    len2 = np.maximum(path.seg_len * path.seg_len, _EPS)
    t = (ap[..., 0] * ab[..., 0] + ap[..., 1] * ab[..., 1]) / len2
    t = np.minimum(np.maximum(t, 0.0), 1.0)
    dx = ap[..., 0] - t * ab[..., 0]
    dy = ap[..., 1] - t * ab[..., 1]
    # degenerate segments never win over a real one at the same distance
    d2 = dx * dx + dy * dy + np.where(path.seg_len > _EPS, 0.0, _EPS)
    j = np.argmin(d2, axis=1)
    rows = np.arange(p.shape[0])
    tj = t[rows, j]
    f = a[rows, j] + tj[:, None] * ab[rows, j]
    s = path.s[rows, j] + tj * path.seg_len[rows, j]
    heading = path.tangent[rows, j]
    rel = p - f
    offset = np.cos(heading) * rel[:, 1] - np.sin(heading) * rel[:, 0]
    return s, f, offset


def vertex_curvature(path: LocalPath) -> tuple[np.ndarray, np.ndarray]:
    """Discrete |curvature| [1/m] at each interior vertex ``(n, M - 2)`` and its arc length [m].

    The turning angle over the mean length of the two adjacent segments; vertices next to a
    zero-length segment count as straight.
    """
    turn = np.abs((path.tangent[:, 1:] - path.tangent[:, :-1] + np.pi) % (2.0 * np.pi) - np.pi)
    ln = path.seg_len
    mean_len = 0.5 * (ln[:, :-1] + ln[:, 1:])
    real = (ln[:, :-1] > 1e-6) & (ln[:, 1:] > 1e-6)
    kappa = np.where(real, turn / np.maximum(mean_len, _EPS), 0.0)
    return kappa, path.s[:, 1:-1]


def curvature_ahead(path: LocalPath, s_from: np.ndarray, horizon: float) -> np.ndarray:
    """Largest |curvature| [1/m] of the path between ``s_from (n,)`` and ``s_from + horizon``."""
    kappa, s_vertex = vertex_curvature(path)
    inside = (s_vertex >= s_from[:, None] - 1e-9) & (s_vertex <= (s_from + horizon)[:, None])
    kappa = np.where(inside, kappa, 0.0)
    return kappa.max(axis=1) if kappa.shape[1] else np.zeros(path.s.shape[0])

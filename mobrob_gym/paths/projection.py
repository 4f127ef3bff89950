"""Vectorised nearest-point kernels for groups of straight and circular segments.

Each kernel takes M query points and n segments of one kind plus the allowed local arc-length
interval ``[lo, hi]`` (M, n) per pair, and returns the local arc length ``u`` (M, n) [m] of
the nearest allowed point and the squared distance ``d2`` (M, n) [m^2]; ``d2`` is ``inf``
where the interval is empty (``lo > hi``). Both are exact (closed form).
"""

from __future__ import annotations

import numpy as np

__all__ = ["project_arcs", "project_lines"]

TAU = 2.0 * np.pi


def project_lines(
    px: np.ndarray,
    py: np.ndarray,
    x0: np.ndarray,
    y0: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Lines from ``(x0, y0)`` (n,) along unit ``(tx, ty)`` (n,); points ``px, py`` (M,)."""
    dx = px[:, None] - x0[None, :]
    dy = py[:, None] - y0[None, :]
    u = np.minimum(np.maximum(dx * tx + dy * ty, lo), hi)
    ex, ey = dx - u * tx, dy - u * ty
    d2 = ex * ex + ey * ey
    d2[lo > hi] = np.inf
    return u, d2


def project_arcs(
    px: np.ndarray,
    py: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    radius: np.ndarray,
    a0: np.ndarray,
    sig: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Arcs around ``(cx, cy)`` (n,) of ``radius`` (n,) from polar angle ``a0`` (n,) turning
    with sign ``sig`` (n,) (+1 counter-clockwise); points ``px, py`` (M,)."""
    dx = px[:, None] - cx[None, :]
    dy = py[:, None] - cy[None, :]
    u_free = radius * ((sig * (np.arctan2(dy, dx) - a0)) % TAU)
    d_free = (np.hypot(dx, dy) - radius) ** 2

    def end_d2(u: np.ndarray) -> np.ndarray:
        a = a0 + sig * u / radius
        ex, ey = dx - radius * np.cos(a), dy - radius * np.sin(a)
        return ex * ex + ey * ey

    # Outside the allowed sub-arc the nearest allowed point is one of its ends.
    d_lo, d_hi = end_d2(lo), end_d2(hi)
    inside = (u_free >= lo) & (u_free <= hi)
    use_lo = d_lo <= d_hi
    u = np.where(inside, u_free, np.where(use_lo, lo, hi))
    d2 = np.where(inside, d_free, np.where(use_lo, d_lo, d_hi))
    d2[lo > hi] = np.inf
    return u, d2

"""Compiled evaluation of paths made of lines and arcs (``mobrob_gym.jit.kernel``).

:meth:`mobrob_gym.paths.Path.point_at` on a 1-D array of arc lengths of a path without spline
segments (every random track, most named ones) runs :func:`points_on_lines_and_arcs`: the
same arithmetic as the numpy expression in ``Path._local`` / ``Path._points`` (its reference
in ``tests/paths/test_path.py``), one pass instead of a dozen small numpy calls (13 -> ~2 us
for the observation's 8 points ahead).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import kernel

__all__ = ["points_on_lines_and_arcs"]


@kernel
def points_on_lines_and_arcs(
    s, closed, length, inner, s0, half_k, is_line, two_over_k, th0, x0, y0, out
):  # pragma: no cover - compiled
    """``out`` (M, 2) [m]: the points at arc lengths ``s`` (M,) [m] (wrapped modulo ``length``
    on a ``closed`` path, else clipped to ``[0, length]``; NaN gives NaN).

    Per segment ``j``: start ``(x0, y0)`` [m], start heading ``th0`` [rad], half curvature
    ``half_k`` [1/m], ``is_line``, ``two_over_k`` (``2 / k`` on arcs) [m], start arc length
    ``s0`` [m]; ``inner`` = ``s0[1:]``, the joins. The point at local arc length ``u`` is the
    start plus the chord (``u`` on a line, ``2 sin(k u / 2) / k`` on an arc) along ``th0 + k u /
    2``.
    """
    for i in range(s.shape[0]):
        v = s[i]
        if v != v:
            out[i, 0] = math.nan
            out[i, 1] = math.nan
            continue
        if closed:
            v = v % length
        elif v < 0.0:
            v = 0.0
        elif v > length:
            v = length
        j = np.searchsorted(inner, v, side="right")
        u = v - s0[j]
        half = half_k[j] * u
        chord = u if is_line[j] else two_over_k[j] * math.sin(half)
        ang = th0[j] + half
        out[i, 0] = x0[j] + chord * math.cos(ang)
        out[i, 1] = y0[j] + chord * math.sin(ang)

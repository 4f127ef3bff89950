"""The env's observation vector in one compiled pass, for paths of lines and arcs.

:meth:`PathFollowEnv._observation <mobrob_gym.envs.path_follow.PathFollowEnv._observation>`
defines the observation (its Python builds it for any path); :func:`observe_lines_and_arcs`
does the same arithmetic in the same order for a path with ``point_tables`` (no splines): the
path points ahead in the estimated robot frame, the next vertex and the heading after it, the
tracking and odometry values, the estimate's standard deviations, the previous action, the
optional scan; then scaled and clipped into float32 (:func:`~mobrob_gym.envs.observation.
scale_clip`). The same float32 vector, bit for bit (``tests/envs/test_observation_kernel.py``).
Why: the Python made about thirty small calls per step, 10 us (BENCHMARKS.md, round 4).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.envs.observation import scale_clip
from mobrob_gym.jit import kernel
from mobrob_gym.paths.path_kernels import _point_on

__all__ = ["observe_lines_and_arcs"]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@kernel
def observe_lines_and_arcs(
    x, y, th, cov, ess, s, offset, heading_error, progress, speed, yaw_rate, steering, a0, a1,
    ranges, offsets, vertex_s, vertices, end_heading, closed, length, inner, s0, half_k,
    is_line, two_over_k, th0, x0, y0, inv_scale, low, high, vals, out,
):  # pragma: no cover - compiled  # fmt: skip
    """The observation (see the module docstring) into ``out`` (float32, the layout's size);
    ``vals`` (float64, the same size) is scratch for the physical values. The estimate ``(x,
    y, th)`` [m, m, rad] and ``cov`` (3, 3); the estimated tracker's ``s``, ``offset``,
    ``heading_error``, ``progress`` [m, m, rad, m]; ``speed``, ``yaw_rate``, ``steering``; the
    previous action ``(a0, a1)``; ``ranges`` (B,) or empty without the scan field; the points
    ahead at ``s + offsets`` (K,); the path's ``vertex_s``, ``vertices`` (V, 2), heading at
    its end ``end_heading`` and ``point_tables`` (``closed`` ... ``y0``)."""
    c = math.cos(th)
    sn = math.sin(th)
    k = offsets.shape[0]
    for j in range(k):
        px, py = _point_on(
            s + offsets[j], closed, length, inner, s0, half_k, is_line, two_over_k, th0, x0, y0
        )
        dx = px - x
        dy = py - y
        vals[2 * j] = dx * c + sn * dy
        vals[2 * j + 1] = dy * c - sn * dx
    nv = vertex_s.shape[0]
    if closed:
        vi = np.searchsorted(vertex_s, s % length, side="right")
        if vi >= nv:
            vi = 0
    else:
        v = 0.0 if s < 0.0 else (length if s > length else s)
        vi = min(np.searchsorted(vertex_s, v, side="right"), nv - 1)
    vx = vertices[vi, 0] - x
    vy = vertices[vi, 1] - y
    if vi + 1 < vertices.shape[0]:
        seg = math.atan2(
            vertices[vi + 1, 1] - vertices[vi, 1], vertices[vi + 1, 0] - vertices[vi, 0]
        )
    else:
        seg = end_heading
    rem = length - progress
    i = 2 * k
    vals[i] = c * vx + sn * vy
    vals[i + 1] = -sn * vx + c * vy
    vals[i + 2] = (seg - th + _PI) % _TWO_PI - _PI
    vals[i + 3] = offset
    vals[i + 4] = heading_error
    vals[i + 5] = speed
    vals[i + 6] = yaw_rate
    vals[i + 7] = steering
    vals[i + 8] = 0.0 if 0.0 > rem else rem  # Python's max(rem, 0.0), NaN kept
    for j in range(3):
        var = cov[j, j]
        vals[i + 9 + j] = math.sqrt(0.0 if 0.0 > var else var)
    vals[i + 12] = ess
    vals[i + 13] = a0
    vals[i + 14] = a1
    for b in range(ranges.shape[0]):
        vals[i + 15 + b] = ranges[b]
    scale_clip(vals, inv_scale, low, high, out)

"""Compiled predict and direct-measurement update of the Gaussian localisers (EKF, dead reckoning).

:mod:`~mobrob_gym.localisation.dead_reckoning` and :mod:`~mobrob_gym.localisation.ekf` define
the filters; their numpy code serves any odometry model, the numeric pose Jacobian and the
beacon update, and is these kernels' reference in the tests
(``tests/localisation/test_gaussian_kernels.py``). The kernels do the same equations for the
common case in one call each, where the numpy code made a dozen small calls (BENCHMARKS.md,
round 4):

- :func:`predict_gaussian`: ``x' = f(x, u)`` through a stock odometry model
  (:func:`~mobrob_gym.world.kinematics.increment_motion`, the arithmetic of
  ``model.propagate``), the closed-form ``F`` of :mod:`~mobrob_gym.localisation.linearise`,
  ``G`` by the same central differences, ``P' = F P F^T + G diag(std^2) G^T`` symmetrised.
- :func:`correct_direct`: the Kalman update (Joseph form, symmetrised) of a measurement of
  one or two state components (``H`` a row selection): the compass (heading) and a GPS fix
  (x, y), with the chi-square gate.

The matrix products are plain loops, where numpy's go through BLAS: the results agree to
rounding (about 1e-16 relative), not bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel
from mobrob_gym.world.kinematics import increment_motion

__all__ = ["correct_direct", "predict_gaussian"]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@inline_kernel
def _moved(x, a, b, c, model, c0, c1):  # pragma: no cover - compiled
    """``model.propagate`` of one pose ``x`` (3,) by the increments ``(a, b[, c])``."""
    d_forward, d_theta = increment_motion(model, a, b, c, c0, c1)
    th = x[2] + d_theta
    return (x[0] + d_forward * math.cos(th), x[1] + d_forward * math.sin(th),
            (th + _PI) % _TWO_PI - _PI)  # fmt: skip


@inline_kernel
def _sandwich(a, p, b, v, out):  # pragma: no cover - compiled
    """``out`` (3, 3) = ``a p a^T + b diag(v) b^T`` symmetrised (``(M + M^T) / 2``), for
    ``a``, ``p`` (3, 3), ``b`` (3, m), ``v`` (m,): loops, no BLAS call for nine numbers."""
    ap = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for n in range(3):
                acc += a[i, n] * p[n, j]
            ap[i, j] = acc
    q = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for n in range(3):
                acc += ap[i, n] * a[j, n]
            for c in range(v.shape[0]):
                acc += b[i, c] * v[c] * b[j, c]
            q[i, j] = acc
    for i in range(3):
        for j in range(3):
            out[i, j] = 0.5 * (q[i, j] + q[j, i])


@kernel
def predict_gaussian(
    x, p, u, rel, absolute, model, c0, c1, step, x_out, p_out
):  # pragma: no cover - compiled
    """The predict step (see the module docstring) from mean ``x`` (3,) and covariance ``p``
    (3, 3) by the increments ``u`` (k,) with noise std ``rel |u| + absolute`` (k,) each,
    finite-difference ``step``; into ``x_out`` (3,), ``p_out`` (3, 3)."""
    k = u.shape[0]
    c = u[2] if k > 2 else 0.0
    nx, ny, nth = _moved(x, u[0], u[1], c, model, c0, c1)
    x_out[0] = nx
    x_out[1] = ny
    x_out[2] = (nth + _PI) % _TWO_PI - _PI  # wrapped again, as propagate_jacobians does
    f = np.eye(3)
    f[0, 2] = -(ny - x[1])
    f[1, 2] = nx - x[0]
    g = np.empty((3, k))
    inc = np.empty(3)
    for j in range(k):
        for i in range(k):
            inc[i] = u[i]
        inc[j] = u[j] + step
        c = inc[2] if k > 2 else 0.0
        px, py, pth = _moved(x, inc[0], inc[1], c, model, c0, c1)
        inc[j] = u[j] - step
        c = inc[2] if k > 2 else 0.0
        mx, my, mth = _moved(x, inc[0], inc[1], c, model, c0, c1)
        g[0, j] = (px - mx) / (2.0 * step)
        g[1, j] = (py - my) / (2.0 * step)
        g[2, j] = ((pth - mth + _PI) % _TWO_PI - _PI) / (2.0 * step)
    var = np.empty(k)
    for j in range(k):
        s = rel[j] * abs(u[j]) + absolute[j]
        var[j] = s * s
    _sandwich(f, p, g, var, p_out)


@kernel
def correct_direct(x, p, idx, nu, r, gate, x_out, p_out):  # pragma: no cover - compiled
    """Kalman update by a measurement of the state components ``idx`` (m,), m = 1 or 2, with
    innovation ``nu`` (m,) and noise variances ``r`` (m,): ``S = P[idx, idx] + diag(r)``, ``K
    = P[:, idx] S^-1``, ``x += K nu`` (heading wrapped), ``P = (I - K H) P (I - K H)^T + K R
    K^T`` symmetrised, into ``x_out``, ``p_out``. With ``gate > 0`` a measurement whose
    ``nu^T S^-1 nu`` exceeds it is dropped (outputs untouched). Returns whether it was used."""
    m = idx.shape[0]
    s = np.empty((m, m))
    for a in range(m):
        for b in range(m):
            s[a, b] = p[idx[a], idx[b]]
        s[a, a] += r[a]
    inv = np.empty((m, m))
    if m == 1:
        inv[0, 0] = 1.0 / s[0, 0]
    else:
        det = s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]
        inv[0, 0] = s[1, 1] / det
        inv[0, 1] = -s[0, 1] / det
        inv[1, 0] = -s[1, 0] / det
        inv[1, 1] = s[0, 0] / det
    if gate > 0.0:
        m2 = 0.0
        for a in range(m):
            for b in range(m):
                m2 += nu[a] * inv[a, b] * nu[b]
        if not m2 <= gate:
            return False
    gain = np.zeros((3, m))
    for i in range(3):
        for b in range(m):
            acc = 0.0
            for a in range(m):
                acc += p[i, idx[a]] * inv[a, b]
            gain[i, b] = acc
    for i in range(3):
        acc = x[i]
        for b in range(m):
            acc += gain[i, b] * nu[b]
        x_out[i] = acc
    x_out[2] = (x_out[2] + _PI) % _TWO_PI - _PI
    a_mat = np.eye(3)  # I - K H
    for i in range(3):
        for b in range(m):
            a_mat[i, idx[b]] -= gain[i, b]
    _sandwich(a_mat, p, gain, r, p_out)
    return True

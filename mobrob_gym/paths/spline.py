"""A cubic spline through waypoints, re-parameterised by arc length.

Construction (done once, vectorised):

1. a ``scipy.interpolate.CubicSpline`` ``r(t)`` through the waypoints in the cumulative chord
   length ``t`` (periodic for closed splines; for open ones not-a-knot, or clamped to a given
   start/end heading);
2. its arc length ``S(t)`` by composite Gauss-Legendre quadrature;
3. a knot grid uniform in arc length inside each waypoint interval, spaced at most ``ds`` [m]
   and fine enough that the chord error ``kappa h^2 / 8`` stays below 0.1 mm; the knots'
   ``t`` are found by Newton's method on ``S(t) = s``;
4. a second cubic spline ``q(s)`` through ``r(t(s_k))`` in the arc length ``s`` itself, which
   is what the segment evaluates. It passes through every waypoint (they are knots) and
   deviates from ``r`` by far less than a micrometre.

Projection: the nearest chord of the knot polyline (within ``kappa h^2 / 8 <= 0.1 mm`` of the
curve), then Newton's method on ``(q(s) - p) . q'(s) = 0``, so the result is within a few
micrometres of the exact nearest point. The single-point hot path picks the nearest knot with
numpy, then refines with plain floats.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from typing import TYPE_CHECKING, Any

import numpy as np

from mobrob_gym.config import check_finite, check_positive
from mobrob_gym.paths.waypoints import validate_waypoints

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

__all__ = ["SplineSegment"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_CHORD_TOL = 1e-4  # [m] max chord error of the knot polyline
_FINE = 0.01  # [m] quadrature sub-interval (in chord length)
_MAX_CURVATURE = 1e3  # [1/m] sharper is a cusp (waypoints that double back), refused: its
# knot spacing sqrt(8 * _CHORD_TOL / curvature) would need billions of knots


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


class SplineSegment:
    """A C2 cubic spline through ``waypoints`` (N, 2) [m], evaluated by arc length.

    Args:
        waypoints: at least 2 points (3 distinct ones when ``closed``), no repeated
            consecutive points. For a closed spline the last point may repeat the first.
        closed: periodic spline back to the first waypoint.
        start_heading, end_heading: optional tangent directions [rad] at the ends (open
            splines only); otherwise not-a-knot end conditions.
        ds: the largest knot spacing [m] (finer where the curvature needs it).
    """

    kind = "spline"

    def __init__(
        self,
        waypoints: Any,
        closed: bool = False,
        start_heading: float | None = None,
        end_heading: float | None = None,
        ds: float = 0.05,
    ) -> None:
        pts = validate_waypoints(waypoints, closed=closed, where="SplineSegment waypoints")
        ds = check_positive("SplineSegment ds", ds, "m")
        if closed and (start_heading is not None or end_heading is not None):
            raise ValueError("SplineSegment: start_heading/end_heading apply to open splines only")
        self.waypoints = pts
        pts.flags.writeable = False
        self.closed = bool(closed)
        self.start_heading_bc = (
            None
            if start_heading is None
            else check_finite("SplineSegment start_heading", start_heading, "rad")
        )
        self.end_heading_bc = (
            None
            if end_heading is None
            else check_finite("SplineSegment end_heading", end_heading, "rad")
        )
        self.ds = ds
        self._build()

    def __reduce__(self) -> tuple[Any, ...]:
        args = (
            self.waypoints.tolist(),
            self.closed,
            self.start_heading_bc,
            self.end_heading_bc,
            self.ds,
        )
        return (SplineSegment, args)

    def __repr__(self) -> str:
        return (
            f"SplineSegment({len(self.waypoints)} waypoints, closed={self.closed}, "
            f"length={self.length:.3f})"
        )

    # ------------------------------------------------------------------ construction
    def _chord_spline(self) -> tuple[CubicSpline, np.ndarray]:
        from scipy.interpolate import CubicSpline  # lazily: only spline tracks need scipy

        pts = self.waypoints
        if self.closed:
            pts = np.vstack([pts, pts[:1]])
        t = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        if self.closed:
            bc: Any = "periodic"
        else:
            hs = (self.start_heading_bc, self.end_heading_bc)
            if hs == (None, None):
                bc = "not-a-knot"
            else:  # clamped where a heading is given, natural elsewhere
                bc = tuple(
                    (2, [0.0, 0.0]) if h is None else (1, [math.cos(h), math.sin(h)]) for h in hs
                )
        return CubicSpline(t, pts, bc_type=bc, axis=0), t

    def _build(self) -> None:
        from scipy.interpolate import CubicSpline

        cs, tk = self._chord_spline()
        d1 = cs.derivative(1)
        d2 = cs.derivative(2)
        n_iv = len(tk) - 1
        # Fine grid in t for quadrature and curvature estimates.
        m = np.maximum(8, np.ceil(np.diff(tk) / _FINE)).astype(int)
        tf = np.concatenate([np.linspace(tk[i], tk[i + 1], m[i] + 1)[:-1] for i in range(n_iv)])
        tf = np.append(tf, tk[-1])

        def speed(t: np.ndarray) -> np.ndarray:
            return np.hypot(*d1(t).T)

        def integral(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            half = 0.5 * (b - a)
            nodes = 0.5 * (a + b)[:, None] + half[:, None] * _GL_X[None, :]
            return half * (speed(nodes.ravel()).reshape(nodes.shape) @ _GL_W)

        sf = np.concatenate([[0.0], np.cumsum(integral(tf[:-1], tf[1:]))])
        wp_idx = np.concatenate([[0], np.cumsum(m)])
        s_wp = sf[wp_idx]
        v1, v2 = d1(tf), d2(tf)
        with np.errstate(divide="ignore", invalid="ignore"):  # a cusp: speed 0, checked below
            kappa = np.abs(v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0]) / np.hypot(*v1.T) ** 3
        sharp = ~(kappa <= _MAX_CURVATURE)  # NaN and inf included
        if sharp.any():
            near = int(np.searchsorted(tk, tf[int(np.argmax(sharp))]))
            raise ValueError(
                f"SplineSegment waypoints: the spline doubles back on itself near waypoint "
                f"{min(near, len(self.waypoints) - 1)} (a turn of radius < "
                f"{1.0 / _MAX_CURVATURE} m); spread the waypoints out or use kind 'polyline'"
            )
        knots = [np.array([0.0])]
        wp_knot = [0]
        for i in range(n_iv):
            kmax = float(kappa[wp_idx[i] : wp_idx[i + 1] + 1].max())
            h = min(self.ds, math.sqrt(8.0 * _CHORD_TOL / kmax)) if kmax > 0 else self.ds
            ell = s_wp[i + 1] - s_wp[i]
            n = max(1, math.ceil(ell / h - 1e-9))
            knots.append(np.append(s_wp[i] + ell * np.arange(1, n) / n, s_wp[i + 1]))
            wp_knot.append(wp_knot[-1] + n)
        s_knots = np.concatenate(knots)
        # t(s) at the knots: interpolate, then Newton on S(t) = s.
        t = np.interp(s_knots, sf, tf)
        for _ in range(3):
            j = np.clip(np.searchsorted(tf, t, side="right") - 1, 0, len(tf) - 2)
            s_t = sf[j] + integral(tf[j], t)
            t = np.clip(t - (s_t - s_knots) / speed(t), tk[0], tk[-1])
        t[wp_knot] = tk  # waypoints exactly
        q = cs(t)
        if self.closed:
            q[-1] = q[0]
            bc: Any = "periodic"
        else:
            bc = ((1, _unit(d1(tk[0]))), (1, _unit(d1(tk[-1]))))
        arc = CubicSpline(s_knots, q, bc_type=bc, axis=0)
        self.length = float(s_knots[-1])
        self._knots = s_knots
        self._knot_list = s_knots.tolist()
        self._inner = s_knots[1:-1].copy()
        self._n = len(s_knots) - 1
        self._c = np.ascontiguousarray(np.moveaxis(arc.c, 0, 1))  # (n, 4, 2), highest power first
        self._cl = self._c.reshape(self._n, 8).tolist()
        self._px = np.ascontiguousarray(q[:, 0])
        self._py = np.ascontiguousarray(q[:, 1])
        self._z = self._px + 1j * self._py  # knots as complex numbers: fast nearest search
        self.breaks = tuple(float(s) for s in s_wp[1:-1])
        self.start = q[0].copy()
        self.end = q[-1].copy()
        for a in (self.start, self.end, self._knots, self._px, self._py, self._c):
            a.flags.writeable = False
        self.start_heading = float(self.heading_at(0.0))
        self.end_heading = float(self.heading_at(self.length))

    # ------------------------------------------------------------------ evaluation
    def _norm(self, u: Any) -> np.ndarray:
        """``u`` wrapped (closed) or clipped (open) into ``[0, length]``."""
        u = np.asarray(u, dtype=np.float64)
        if self.closed:
            return np.mod(u, self.length)
        return np.minimum(np.maximum(u, 0.0), self.length)

    def derivs(self, u: np.ndarray, order: int) -> list[np.ndarray]:
        """``[q, q', q''][: order + 1]`` at ``u`` (already in ``[0, length]``), each (..., 2)."""
        j = np.searchsorted(self._inner, u, side="right")
        c = self._c[j]  # (..., 4, 2)
        t = (u - self._knots[j])[..., None]
        c3, c2, c1 = c[..., 0, :], c[..., 1, :], c[..., 2, :]
        out = [((c3 * t + c2) * t + c1) * t + c[..., 3, :]]
        if order >= 1:
            out.append((3.0 * c3 * t + 2.0 * c2) * t + c1)
        if order >= 2:
            out.append(6.0 * c3 * t + 2.0 * c2)
        return out

    def _derivs(self, u: Any, order: int) -> list[np.ndarray]:
        return self.derivs(self._norm(u), order)

    def point_at(self, u: Any) -> np.ndarray:
        return self._derivs(u, 0)[0]

    def heading_at(self, u: Any) -> np.ndarray:
        d = self._derivs(u, 1)[1]
        return np.arctan2(d[..., 1], d[..., 0])

    def curvature_at(self, u: Any) -> np.ndarray:
        _, d1, d2 = self._derivs(u, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return cross / np.hypot(d1[..., 0], d1[..., 1]) ** 3

    def tangent_at(self, u: Any) -> np.ndarray:
        d = self._derivs(u, 1)[1]
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def _eval_scalar(self, u: float) -> tuple[float, float, float, float, float, float]:
        if self.closed:
            u %= self.length
        j = bisect_right(self._knot_list, u) - 1
        j = 0 if j < 0 else (self._n - 1 if j >= self._n else j)
        t = u - self._knot_list[j]
        ax, ay, bx, by, cx, cy, dx, dy = self._cl[j]
        x = ((ax * t + bx) * t + cx) * t + dx
        y = ((ay * t + by) * t + cy) * t + dy
        vx = (3.0 * ax * t + 2.0 * bx) * t + cx
        vy = (3.0 * ay * t + 2.0 * by) * t + cy
        return x, y, vx, vy, 6.0 * ax * t + 2.0 * bx, 6.0 * ay * t + 2.0 * by

    def frame_scalar(self, u: float) -> tuple[float, float, float, float]:
        x, y, vx, vy, _, _ = self._eval_scalar(u)
        n = math.hypot(vx, vy)
        return x, y, vx / n, vy / n

    def bbox(self) -> tuple[float, float, float, float]:
        pts = self.point_at(np.linspace(0.0, self.length, 8 * self._n + 1))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def to_spec(self) -> dict[str, Any]:
        spec: dict[str, Any] = {
            "type": "spline",
            "waypoints": self.waypoints.tolist(),
            "closed": self.closed,
        }
        if self.start_heading_bc is not None:
            spec["start_heading"] = self.start_heading_bc
        if self.end_heading_bc is not None:
            spec["end_heading"] = self.end_heading_bc
        if self.ds != 0.05:
            spec["ds"] = self.ds
        return spec

    # ------------------------------------------------------------------ projection
    def project_scalar(self, x: float, y: float, lo: float, hi: float) -> tuple[float, float]:
        """Nearest point with ``u`` in ``[lo, hi]`` (``0 <= lo <= hi <= length``)."""
        kl = self._knot_list
        i0 = bisect_left(kl, lo)
        i1 = bisect_right(kl, hi)
        if i1 - i0 > 1:
            k = i0 + int(np.abs(self._z[i0:i1] - complex(x, y)).argmin())
            a = kl[k - 1] if k > 0 else 0.0
            b = kl[k + 1] if k < self._n else self.length
            a = lo if a < lo else a
            b = hi if b > hi else b
            u = kl[k]
        else:
            a, b, u = lo, hi, 0.5 * (lo + hi)
        return self._newton_scalar(x, y, u, a, b)

    def _newton_scalar(
        self, x: float, y: float, u: float, a: float, b: float
    ) -> tuple[float, float]:
        """Newton on ``(q(u) - p) . q'(u) = 0`` from ``u``, kept in ``[a, b]``; where the
        distance is locally concave it steps to the bound on the descending side."""
        best_u, best_d2 = u, math.inf
        for _ in range(6):
            qx, qy, vx, vy, wx, wy = self._eval_scalar(u)
            ex, ey = qx - x, qy - y
            d2 = ex * ex + ey * ey
            if d2 < best_d2:
                best_u, best_d2 = u, d2
            f = ex * vx + ey * vy
            fp = vx * vx + vy * vy + ex * wx + ey * wy
            step = -f / fp if fp > 1e-9 else (a - u if f > 0 else b - u)
            u_new = min(max(u + step, a), b)
            if abs(u_new - u) < 1e-7:  # [m]
                break
            u = u_new
        return best_u, best_d2

    def project_window(
        self, px: np.ndarray, py: np.ndarray, lo: np.ndarray, hi: np.ndarray, wrap: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Nearest points for arrays ``px, py`` (M,) with ``u`` in ``[lo, hi]`` (M,).

        Returns ``(u, d2)``; ``d2`` is ``inf`` where ``lo > hi`` (empty window). ``wrap``
        (closed splines, whole-curve search) lets the refinement cross ``s = 0``.
        """
        kn = self._knots
        ax, ay = self._px[:-1], self._py[:-1]
        dx, dy = np.diff(self._px), np.diff(self._py)
        h = np.diff(kn)
        len2 = dx * dx + dy * dy
        m = len(px)
        j_best = np.zeros(m, dtype=np.intp)
        u0 = np.zeros(m)
        d_best = np.full(m, np.inf)
        chunk = max(1, 400_000 // self._n)
        for c0 in range(0, m, chunk):
            sl = slice(c0, c0 + chunk)
            qx, qy = px[sl, None], py[sl, None]
            tlo = np.clip((lo[sl, None] - kn[None, :-1]) / h, 0.0, 1.0)
            thi = np.clip((hi[sl, None] - kn[None, :-1]) / h, 0.0, 1.0)
            t = ((qx - ax) * dx + (qy - ay) * dy) / len2
            t = np.minimum(np.maximum(t, tlo), thi)
            ex, ey = ax + t * dx - qx, ay + t * dy - qy
            d2 = ex * ex + ey * ey
            empty = (kn[None, 1:] < lo[sl, None]) | (kn[None, :-1] > hi[sl, None])
            d2[empty] = np.inf
            j = d2.argmin(axis=1)
            r = np.arange(len(j))
            j_best[sl], d_best[sl] = j, d2[r, j]
            u0[sl] = kn[j] + t[r, j] * h[j]
        valid = np.isfinite(d_best)
        # Newton within the chord's piece and its neighbours (clipped to the window).
        a = kn[np.maximum(j_best - 1, 0)]
        b = kn[np.minimum(j_best + 2, self._n)]
        if wrap:
            a = np.where(j_best == 0, -h[-1], a)
            b = np.where(j_best == self._n - 1, self.length + h[0], b)
        else:
            a, b = np.maximum(a, lo), np.minimum(b, hi)
        u = u0
        p = np.stack([px, py], axis=-1)
        q0 = self.point_at(u0)
        d2_0 = np.sum((q0 - p) ** 2, axis=-1)
        for _ in range(3):
            q, v, w = self._derivs(u, 2)
            e = q - p
            f = np.sum(e * v, axis=-1)
            fp = np.sum(v * v, axis=-1) + np.sum(e * w, axis=-1)
            step = np.where(fp > 1e-9, -f / np.where(fp > 1e-9, fp, 1.0), 0.0)
            u = np.clip(u + step, a, b)
        d2 = np.sum((self.point_at(u) - p) ** 2, axis=-1)
        better = d2 < d2_0
        u = np.where(better, u, u0)
        d2 = np.where(better, d2, d2_0)
        if wrap:
            u = u % self.length
        d2[~valid] = np.inf
        return u, d2

"""Straight and circular path segments: closed-form geometry and exact projection.

Every segment is parameterised by its own arc length ``u`` in ``[0, length]`` [m] and offers
the same small interface, which :class:`mobrob_gym.paths.Path` chains together:

- ``length`` [m], ``start`` / ``end`` (2,) [m], ``start_heading`` / ``end_heading`` [rad];
- ``point_at(u) -> (..., 2)``, ``heading_at(u) -> (...)``, ``curvature_at(u) -> (...)``
  (vectorised over arrays of ``u``; ``u`` is clipped into ``[0, length]``);
- ``frame_scalar(u) -> (x, y, tx, ty)``: point and unit tangent as plain floats (hot path);
- ``project_scalar(x, y, lo, hi) -> (u, d2)``: the nearest point to ``(x, y)`` restricted to
  ``u`` in ``[lo, hi]`` and its squared distance [m^2], in plain floats (hot path);
- ``breaks``: arc lengths of interior break points (none for lines and arcs);
- ``bbox() -> (xmin, ymin, xmax, ymax)`` [m], exact;
- ``to_spec() -> dict``: a JSON/YAML-ready description that ``segment_from_spec`` rebuilds.

Arcs turn counter-clockwise for a positive ``sweep`` (curvature ``+1/radius``, the centre on
the left of the direction of travel) and clockwise for a negative one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.config import check_finite, check_positive

__all__ = ["MIN_SEGMENT_LENGTH", "ArcSegment", "LineSegment"]

TAU = 2.0 * math.pi
MIN_SEGMENT_LENGTH = 1e-9  # [m] shorter segments are rejected


def as_point(name: str, value: Any) -> tuple[float, float]:
    """``value`` as a finite ``(x, y)`` pair of floats [m]; ``ValueError`` naming ``name``."""
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of numbers (x, y) [m], got {value!r}") from None
    return check_finite(f"{name}[0]", x, "m"), check_finite(f"{name}[1]", y, "m")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    a.flags.writeable = False
    return a


class LineSegment:
    """A straight segment from ``start`` to ``end`` [m]; curvature 0."""

    kind = "line"
    __slots__ = ("_x0", "_y0", "end", "end_heading", "length", "start", "start_heading", "tx", "ty")

    def __init__(self, start: Any, end: Any) -> None:
        x0, y0 = as_point("LineSegment start", start)
        x1, y1 = as_point("LineSegment end", end)
        length = math.hypot(x1 - x0, y1 - y0)
        if not length >= MIN_SEGMENT_LENGTH:
            raise ValueError(
                f"LineSegment from {(x0, y0)} to {(x1, y1)} has length {length} [m]; "
                f"its end points must differ by at least {MIN_SEGMENT_LENGTH} m"
            )
        self._x0, self._y0 = x0, y0
        self.length = length
        self.tx, self.ty = (x1 - x0) / length, (y1 - y0) / length
        self.start = _readonly([x0, y0])
        self.end = _readonly([x1, y1])
        self.start_heading = self.end_heading = math.atan2(self.ty, self.tx)

    breaks: tuple[float, ...] = ()

    def __repr__(self) -> str:
        return f"LineSegment(start={self.start.tolist()}, end={self.end.tolist()})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (LineSegment, (self.start.tolist(), self.end.tolist()))

    def point_at(self, u: Any) -> np.ndarray:
        u = np.clip(np.asarray(u, dtype=np.float64), 0.0, self.length)
        return np.stack([self._x0 + u * self.tx, self._y0 + u * self.ty], axis=-1)

    def heading_at(self, u: Any) -> np.ndarray:
        return np.full(np.shape(u), self.start_heading)

    def curvature_at(self, u: Any) -> np.ndarray:
        return np.zeros(np.shape(u))

    def frame_scalar(self, u: float) -> tuple[float, float, float, float]:
        return self._x0 + u * self.tx, self._y0 + u * self.ty, self.tx, self.ty

    def project_scalar(self, x: float, y: float, lo: float, hi: float) -> tuple[float, float]:
        tx, ty = self.tx, self.ty
        dx, dy = x - self._x0, y - self._y0
        u = dx * tx + dy * ty
        if u < lo:
            u = lo
        elif u > hi:
            u = hi
        ex, ey = dx - u * tx, dy - u * ty
        return u, ex * ex + ey * ey

    def bbox(self) -> tuple[float, float, float, float]:
        (x0, y0), (x1, y1) = self.start, self.end
        return min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)

    def to_spec(self) -> dict[str, Any]:
        return {"type": "line", "start": self.start.tolist(), "end": self.end.tolist()}


class ArcSegment:
    """A circular arc around ``center`` [m] of ``radius`` [m], from ``start_angle`` [rad]
    (the polar angle of the start point seen from the centre) through ``sweep`` [rad]
    (> 0 counter-clockwise, < 0 clockwise, ``0 < |sweep| <= 2 pi``).

    Length ``radius * |sweep|``, curvature ``sign(sweep) / radius``. Use
    :meth:`from_start` to build one from a start pose.
    """

    kind = "arc"
    __slots__ = (
        "_sig",
        "center",
        "curvature",
        "cx",
        "cy",
        "end",
        "end_heading",
        "length",
        "radius",
        "start",
        "start_angle",
        "start_heading",
        "sweep",
    )

    def __init__(self, center: Any, radius: float, start_angle: float, sweep: float) -> None:
        cx, cy = as_point("ArcSegment center", center)
        radius = check_positive("ArcSegment radius", radius, "m")
        start_angle = check_finite("ArcSegment start_angle", start_angle, "rad")
        sweep = check_finite("ArcSegment sweep", sweep, "rad")
        if not 0.0 < abs(sweep) <= TAU + 1e-12:
            raise ValueError(
                f"ArcSegment sweep must satisfy 0 < |sweep| <= 2 pi [rad], got {sweep}"
            )
        if radius * abs(sweep) < MIN_SEGMENT_LENGTH:
            raise ValueError(
                f"ArcSegment radius {radius} [m] x sweep {sweep} [rad] is shorter than "
                f"{MIN_SEGMENT_LENGTH} m"
            )
        self._setup(cx, cy, radius, start_angle, sweep)

    def _setup(self, cx: float, cy: float, radius: float, start_angle: float, sweep: float) -> None:
        """Fill the fields from checked plain floats."""
        self.cx, self.cy = cx, cy
        self.center = _readonly([cx, cy])
        self.radius = radius
        self.start_angle = start_angle
        self.sweep = sweep
        self._sig = 1.0 if sweep > 0 else -1.0
        self.length = radius * abs(sweep)
        self.curvature = self._sig / radius
        a1 = start_angle + sweep
        self.start = _readonly(
            [cx + radius * math.cos(start_angle), cy + radius * math.sin(start_angle)]
        )
        self.end = _readonly([cx + radius * math.cos(a1), cy + radius * math.sin(a1)])
        half_pi = 0.5 * math.pi * self._sig
        self.start_heading = math.remainder(start_angle + half_pi, TAU)
        self.end_heading = math.remainder(a1 + half_pi, TAU)

    breaks: tuple[float, ...] = ()

    @classmethod
    def from_start(cls, start: Any, heading: float, radius: float, sweep: float) -> ArcSegment:
        """The arc leaving ``start`` [m] with ``heading`` [rad], turning through ``sweep``
        [rad] (> 0 left) on a circle of ``radius`` [m]."""
        x, y = as_point("ArcSegment start", start)
        heading = check_finite("ArcSegment heading", heading, "rad")
        radius = check_positive("ArcSegment radius", radius, "m")
        sig = 1.0 if check_finite("ArcSegment sweep", sweep, "rad") > 0 else -1.0
        center = (x - sig * radius * math.sin(heading), y + sig * radius * math.cos(heading))
        return cls(center, radius, heading - sig * 0.5 * math.pi, sweep)

    @classmethod
    def trusted_from_start(
        cls, x: float, y: float, heading: float, radius: float, sweep: float
    ) -> ArcSegment:
        """:meth:`from_start` without the argument checks, for a generator's own plain
        floats (finite, ``radius > 0``, ``0 < |sweep| <= 2 pi``, ``radius |sweep| >=
        MIN_SEGMENT_LENGTH``): the same segment, bit for bit."""
        sig = 1.0 if sweep > 0 else -1.0
        arc = cls.__new__(cls)
        arc._setup(
            x - sig * radius * math.sin(heading),
            y + sig * radius * math.cos(heading),
            radius,
            heading - sig * 0.5 * math.pi,
            sweep,
        )
        return arc

    def __repr__(self) -> str:
        return (
            f"ArcSegment(center={self.center.tolist()}, radius={self.radius}, "
            f"start_angle={self.start_angle}, sweep={self.sweep})"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (ArcSegment, (self.center.tolist(), self.radius, self.start_angle, self.sweep))

    def _angle(self, u: Any) -> np.ndarray:
        u = np.clip(np.asarray(u, dtype=np.float64), 0.0, self.length)
        return self.start_angle + self._sig * u / self.radius

    def point_at(self, u: Any) -> np.ndarray:
        a = self._angle(u)
        return np.stack([self.cx + self.radius * np.cos(a), self.cy + self.radius * np.sin(a)], -1)

    def heading_at(self, u: Any) -> np.ndarray:
        a = self._angle(u) + self._sig * 0.5 * np.pi
        return (a + np.pi) % TAU - np.pi

    def curvature_at(self, u: Any) -> np.ndarray:
        return np.full(np.shape(u), self.curvature)

    def frame_scalar(self, u: float) -> tuple[float, float, float, float]:
        sig = self._sig
        a = self.start_angle + sig * u / self.radius
        c, s = math.cos(a), math.sin(a)
        return self.cx + self.radius * c, self.cy + self.radius * s, -sig * s, sig * c

    def project_scalar(self, x: float, y: float, lo: float, hi: float) -> tuple[float, float]:
        r, sig, a0 = self.radius, self._sig, self.start_angle
        dx, dy = x - self.cx, y - self.cy
        u = r * ((sig * (math.atan2(dy, dx) - a0)) % TAU)
        if lo <= u <= hi:
            d = math.hypot(dx, dy) - r
            return u, d * d
        # Outside the allowed sub-arc: the distance grows with the angular distance from the
        # foot point, so the nearest allowed point is one of the two ends.
        a = a0 + sig * lo / r
        ex, ey = dx - r * math.cos(a), dy - r * math.sin(a)
        d_lo = ex * ex + ey * ey
        a = a0 + sig * hi / r
        ex, ey = dx - r * math.cos(a), dy - r * math.sin(a)
        d_hi = ex * ex + ey * ey
        return (lo, d_lo) if d_lo <= d_hi else (hi, d_hi)

    def bbox(self) -> tuple[float, float, float, float]:
        a0, a1 = sorted((self.start_angle, self.start_angle + self.sweep))
        xs = [float(self.start[0]), float(self.end[0])]
        ys = [float(self.start[1]), float(self.end[1])]
        # Axis extremes at polar angles k * pi / 2 inside the swept range.
        k = math.ceil(a0 / (0.5 * math.pi))
        while k * 0.5 * math.pi <= a1:
            a = k * 0.5 * math.pi
            xs.append(self.cx + self.radius * math.cos(a))
            ys.append(self.cy + self.radius * math.sin(a))
            k += 1
        return min(xs), min(ys), max(xs), max(ys)

    def to_spec(self) -> dict[str, Any]:
        return {
            "type": "arc",
            "center": self.center.tolist(),
            "radius": self.radius,
            "start_angle": self.start_angle,
            "sweep": self.sweep,
        }

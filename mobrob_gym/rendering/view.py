"""World-to-screen transform: aspect ratio kept, y up, a margin in pixels. Pure numpy."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["ViewTransform"]


class ViewTransform:
    """Maps world points [m] to screen pixels for a ``width`` x ``height`` [px] canvas.

    The world rectangle ``bounds = (xmin, ymin, xmax, ymax)`` [m] is scaled uniformly (same
    pixels per metre on both axes) to fit inside the canvas less ``margin`` [px] on every side,
    and centred; world +y points up the screen. Points outside the bounds map outside the
    drawable area (pygame clips them).
    """

    def __init__(
        self,
        bounds: tuple[float, float, float, float],
        width: int,
        height: int,
        margin: int = 20,
    ) -> None:
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        if not all(math.isfinite(b) for b in (xmin, ymin, xmax, ymax)):
            raise ValueError(f"view bounds must be finite [m], got {bounds!r}")
        if xmax <= xmin or ymax <= ymin:
            raise ValueError(
                f"view bounds must be (xmin, ymin, xmax, ymax) with xmax > xmin and "
                f"ymax > ymin [m], got {bounds!r}"
            )
        usable_w, usable_h = width - 2 * margin, height - 2 * margin
        if usable_w <= 0 or usable_h <= 0:
            raise ValueError(
                f"margin {margin} [px] leaves no room on a {width}x{height} [px] canvas; "
                "use a smaller margin"
            )
        self.bounds = (xmin, ymin, xmax, ymax)
        self.width, self.height = int(width), int(height)
        self.scale = min(usable_w / (xmax - xmin), usable_h / (ymax - ymin))  # [px/m]
        # screen = (x * s + ox, -y * s + oy): the bounds' centre lands on the canvas centre
        self._ox = width / 2 - 0.5 * (xmin + xmax) * self.scale
        self._oy = height / 2 + 0.5 * (ymin + ymax) * self.scale

    @classmethod
    def centred(
        cls, centre: tuple[float, float], view_size: float, width: int, height: int, margin: int
    ) -> ViewTransform:
        """A view ``view_size`` [m] across (the shorter usable side) centred on ``centre``."""
        cx, cy = float(centre[0]), float(centre[1])
        half = 0.5 * view_size
        return cls((cx - half, cy - half, cx + half, cy + half), width, height, margin)

    def key(self) -> tuple[float, float, float, int, int]:
        """Identifies the mapping (for caching what was drawn with it)."""
        return (self.scale, self._ox, self._oy, self.width, self.height)

    def to_screen(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 2) [m] -> screen points (..., 2) [px], float."""
        pts = np.asarray(points, dtype=float)
        out = np.empty_like(pts)
        out[..., 0] = pts[..., 0] * self.scale + self._ox
        out[..., 1] = self._oy - pts[..., 1] * self.scale
        return out

    def point(self, x: float, y: float) -> tuple[float, float]:
        """One world point [m] -> screen (px, py) [px], plain floats (no numpy overhead)."""
        return (x * self.scale + self._ox, self._oy - y * self.scale)

    def to_world(self, screen: np.ndarray) -> np.ndarray:
        """Screen points (..., 2) [px] -> world points (..., 2) [m] (inverse of to_screen)."""
        pts = np.asarray(screen, dtype=float)
        out = np.empty_like(pts)
        out[..., 0] = (pts[..., 0] - self._ox) / self.scale
        out[..., 1] = (self._oy - pts[..., 1]) / self.scale
        return out

    def length(self, metres: float) -> float:
        """A length [m] in pixels."""
        return metres * self.scale

    def visible_world(self) -> tuple[float, float, float, float]:
        """World rectangle (xmin, ymin, xmax, ymax) [m] covered by the whole canvas."""
        (x0, y1), (x1, y0) = self.to_world(np.array([[0.0, 0.0], [self.width, self.height]]))
        return float(x0), float(y0), float(x1), float(y1)

"""Drawing beliefs: the MCL particles, and a second belief beside the first (dead reckoning
in teleoperation) as a hollow outline of the robot. Like :mod:`.layers`: numpy geometry, pygame
imported lazily, the many particles written into the pixel array in one vectorised step."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.rendering.layers import (
    arrow,
    blend_pixels,
    covariance_ellipse,
    rotated_rectangles,
)
from mobrob_gym.rendering.palette import COLOURS, import_pygame
from mobrob_gym.rendering.view import ViewTransform

__all__ = ["draw_ghost", "draw_particles"]


def _square_offsets(size: int) -> np.ndarray:
    """Pixel offsets (size^2, 2) of a ``size`` x ``size`` [px] square about its centre."""
    r = np.arange(size, dtype=float) - (size - 1) // 2
    return np.stack(np.meshgrid(r, r, indexing="ij"), axis=-1).reshape(-1, 2)


def draw_particles(
    surface: Any,
    view: ViewTransform,
    particles: np.ndarray,
    weights: np.ndarray | None,
    size: int = 3,
    alpha: float = 0.6,
) -> None:
    """Particles as ``size`` x ``size`` px dots with a fainter heading tick (``size + 2`` px,
    at least 5), opacity ``alpha + (1 - alpha) * weight / max weight``. One vectorised pixel
    write for all (no per-particle call)."""
    n = len(particles)
    if n == 0:
        return
    xy = view.to_screen(particles[:, :2])
    if weights is not None and np.isfinite(weights).all() and weights.max() > 0:
        opacity = alpha + (1.0 - alpha) * weights / weights.max()
    else:
        opacity = np.ones(n)
    heading = np.stack([np.cos(particles[:, 2]), -np.sin(particles[:, 2])], axis=1)
    offsets = _square_offsets(size)
    dots = xy[:, None, :] + offsets
    steps = np.arange(2.0, max(5, size + 2) + 1.0)
    ticks = xy[:, None, :] + steps[None, :, None] * heading[:, None, :]
    pts = np.concatenate([ticks.reshape(-1, 2), dots.reshape(-1, 2)], axis=0)
    alphas = np.concatenate(
        [np.repeat(0.6 * opacity, len(steps)), np.repeat(opacity, len(offsets))]
    )
    blend_pixels(surface, pts, COLOURS["particle"], alphas)


def draw_ghost(
    surface: Any,
    view: ViewTransform,
    pose: np.ndarray,
    cov: np.ndarray | None,
    length: float,
    width: float,
    body_offset: float,
) -> None:
    """A second belief (dead reckoning): the robot's body as a hollow outline at ``pose``,
    a heading arrow (>= 18 px) and, with ``cov``, the 95 % position ellipse's outline."""
    pg = import_pygame()
    if not np.isfinite(pose).all():
        return
    colour = COLOURS["ghost"]
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = math.cos(th), math.sin(th)
    body = np.array([[x + body_offset * c, y + body_offset * s, th, length, width]])
    corners = view.to_screen(rotated_rectangles(body))[0]
    if np.abs(corners).max() < 1e6:  # pygame's coordinates are 32-bit
        pg.draw.polygon(surface, colour, corners.tolist(), 2)
    if cov is not None and np.isfinite(cov).all():
        ring = view.to_screen(covariance_ellipse(pose[:2], cov[:2, :2]))
        if np.ptp(ring, axis=0).max() >= 3 and np.abs(ring).max() < 1e6:
            pg.draw.lines(surface, colour, True, ring.tolist(), 1)
    centre = view.point(x, y)
    if max(abs(centre[0]), abs(centre[1])) < 1e6:
        arrow(surface, centre, th, max(18.0, view.length(0.6 * length)), colour, 2)

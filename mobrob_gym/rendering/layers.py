"""Drawing each part of a :class:`~mobrob_gym.rendering.scene.Scene` on a pygame Surface.

Every function takes the target surface and the :class:`ViewTransform`; geometry is computed
with numpy on whole arrays, and pygame is called once per drawn primitive only for the few big
ones (walls, wheels, corridor quads). Many small things (particles, beam end points) are written
straight into the pixel array in one vectorised step. Nothing here imports pygame at module
import time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mobrob_gym.rendering.palette import COLOURS, import_pygame
from mobrob_gym.rendering.view import ViewTransform

__all__ = [
    "CHI2_95_2DOF",
    "arrow",
    "blend_pixels",
    "covariance_ellipse",
    "draw_beams",
    "draw_corridor",
    "draw_estimate",
    "draw_grid",
    "draw_landmarks",
    "draw_marker",
    "draw_panel",
    "draw_path",
    "draw_robot",
    "draw_scale_bar",
    "draw_trail",
    "draw_walls",
    "nice_step",
    "rotated_rectangles",
]

CHI2_95_2DOF = 5.991464547107979  # chi-square quantile, 2 dof, p = 0.95 [-]

Colour = tuple[int, int, int]


def nice_step(raw: float) -> float:
    """The smallest of 1, 2, 5 x 10^k that is >= ``raw`` (> 0): grid and scale-bar steps."""
    exp = math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**exp >= raw * (1 - 1e-9):
            return m * 10.0**exp
    return 10.0 ** (exp + 1)  # pragma: no cover - unreachable


def rotated_rectangles(rects: np.ndarray) -> np.ndarray:
    """Corners (K, 4, 2) [m] of rectangles ``(x, y, angle, length, width)`` (K, 5)."""
    x, y, a, length, width = (rects[:, i : i + 1] for i in range(5))
    lx = np.array([0.5, 0.5, -0.5, -0.5]) * length  # (K, 4) along the angle
    ly = np.array([0.5, -0.5, -0.5, 0.5]) * width
    c, s = np.cos(a), np.sin(a)
    return np.stack([x + c * lx - s * ly, y + s * lx + c * ly], axis=-1)


def covariance_ellipse(
    mean: np.ndarray, cov_xy: np.ndarray, n: int = 48, chi2: float = CHI2_95_2DOF
) -> np.ndarray:
    """Points (n, 2) [m] of the ``chi2`` confidence ellipse of a 2-D Gaussian (default 95 %).

    Semi-axes are ``sqrt(chi2 * eigenvalue)`` along the eigenvectors of the symmetrised
    ``cov_xy`` [m^2]; negative eigenvalues (round-off) are clipped to 0.
    """
    sym = 0.5 * (cov_xy + cov_xy.T)
    evals, evecs = np.linalg.eigh(sym)
    axes = np.sqrt(chi2 * np.clip(evals, 0.0, None))
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    unit = np.stack([np.cos(t), np.sin(t)], axis=0)  # (2, n)
    return mean[None, :2] + ((evecs * axes) @ unit).T


def blend_pixels(surface: Any, xy: np.ndarray, colour: Colour, alpha: np.ndarray | float) -> None:
    """Alpha-blend ``colour`` into the pixels at screen points ``xy`` (P, 2) [px], vectorised.

    Works on the surface's packed 32-bit pixels (``surfarray.pixels2d``) with integer
    arithmetic, two 8-bit channels per multiply; needs a 4-byte-per-pixel surface. Points off
    the canvas are dropped; where points repeat, the last one wins (no build-up).
    """
    pg = import_pygame()
    if surface.get_bytesize() != 4:
        raise ValueError(f"blend_pixels needs a 32-bit surface, got {surface.get_bitsize()}-bit")
    w, h = surface.get_size()
    x, y = xy[:, 0], xy[:, 1]
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    if not inside.any():
        return
    ix, iy = x[inside].astype(np.intp), y[inside].astype(np.intp)
    a = np.broadcast_to(np.asarray(alpha, dtype=float), (len(xy),))[inside]
    a = np.rint(np.clip(a, 0.0, 1.0) * 256.0).astype(np.uint32)
    src = np.uint32(surface.map_rgb(colour))
    src_rb, src_g = src & np.uint32(0xFF00FF), src & np.uint32(0x00FF00)
    pixels = pg.surfarray.pixels2d(surface)  # (W, H) uint32 view; locks the surface
    try:
        old = pixels[ix, iy].astype(np.uint32)
        keep = np.uint32(256) - a
        rb = ((old & np.uint32(0xFF00FF)) * keep + src_rb * a) >> np.uint32(8)
        g = ((old & np.uint32(0x00FF00)) * keep + src_g * a) >> np.uint32(8)
        new = (rb & np.uint32(0xFF00FF)) | (g & np.uint32(0x00FF00)) | (old & np.uint32(0xFF000000))
        pixels[ix, iy] = new
    finally:
        del pixels  # unlocks the surface for later pygame.draw calls


def draw_grid(surface: Any, view: ViewTransform, target_lines: int = 10) -> float:
    """Light grid lines at a round step [m] (about ``target_lines`` across); returns the step."""
    pg = import_pygame()
    x0, y0, x1, y1 = view.visible_world()
    step = nice_step(max(x1 - x0, y1 - y0) / target_lines)
    colour = COLOURS["grid"]
    w, h = view.width, view.height
    for gx in np.arange(math.ceil(x0 / step), math.floor(x1 / step) + 1) * step:
        px = view.point(float(gx), 0.0)[0]
        pg.draw.line(surface, colour, (px, 0), (px, h))
    for gy in np.arange(math.ceil(y0 / step), math.floor(y1 / step) + 1) * step:
        py = view.point(0.0, float(gy))[1]
        pg.draw.line(surface, colour, (0, py), (w, py))
    return step


def _on_canvas(view: ViewTransform, points: np.ndarray, pad: float = 10.0) -> np.ndarray:
    """Screen positions (K, 2) [px] of the finite ``points`` within ``pad`` [px] of the canvas."""
    xy = view.to_screen(points)
    with np.errstate(invalid="ignore"):
        keep = (
            (xy[:, 0] > -pad)
            & (xy[:, 0] < view.width + pad)
            & (xy[:, 1] > -pad)
            & (xy[:, 1] < view.height + pad)
        )
    return xy[keep]


def _decimate(points: np.ndarray, view: ViewTransform, min_px: float = 2.0) -> np.ndarray:
    """Every k-th point so that neighbours are about ``min_px`` apart on screen (ends kept)."""
    if len(points) < 3:
        return points
    spacing = float(np.median(np.linalg.norm(np.diff(points, axis=0), axis=1))) * view.scale
    stride = int(min_px / spacing) if spacing > 0 else 1
    if stride <= 1:
        return points
    idx = np.arange(0, len(points), stride)
    if idx[-1] != len(points) - 1:
        idx = np.append(idx, len(points) - 1)
    return points[idx]


def draw_corridor(
    surface: Any,
    view: ViewTransform,
    points: np.ndarray,
    closed: bool,
    half_width: float,
    vertices: np.ndarray | None,
) -> None:
    """The corridor as a shaded band of half-width ``half_width`` [m] around the centre line.

    Drawn as one quad per centre-line segment (a single band polygon would leave holes where
    the path crosses itself, e.g. a figure eight), plus discs at the vertices to round corners.
    """
    pg = import_pygame()
    r_px = view.length(half_width)
    if r_px < 1.0 or len(points) < 2:
        return
    pts = _decimate(points, view)
    if closed:
        tangent = np.roll(pts, -1, axis=0) - np.roll(pts, 1, axis=0)
    else:
        tangent = np.gradient(pts, axis=0)
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1) / np.maximum(norm, 1e-12)
    left = view.to_screen(pts + half_width * normal)
    right = view.to_screen(pts - half_width * normal)
    nxt = np.roll(np.arange(len(pts)), -1) if closed else np.arange(1, len(pts))
    cur = np.arange(len(nxt))
    quads = np.stack([left[cur], left[nxt], right[nxt], right[cur]], axis=1)  # (Q, 4, 2)
    lo, hi = quads.min(axis=1), quads.max(axis=1)
    vis = (hi[:, 0] >= 0) & (lo[:, 0] < view.width) & (hi[:, 1] >= 0) & (lo[:, 1] < view.height)
    colour = COLOURS["corridor"]
    for quad in quads[vis].tolist():
        pg.draw.polygon(surface, colour, quad)
    if vertices is not None:
        for vx, vy in _on_canvas(view, vertices, r_px).tolist():
            pg.draw.circle(surface, colour, (vx, vy), r_px)


def draw_path(
    surface: Any,
    view: ViewTransform,
    points: np.ndarray,
    closed: bool,
    vertices: np.ndarray | None,
) -> None:
    """The centre line (2 px) and small square marks at the vertices."""
    pg = import_pygame()
    if len(points) >= 2:
        pts = view.to_screen(_decimate(points, view, 1.0)).tolist()
        pg.draw.lines(surface, COLOURS["path"], closed, pts, 2)
    if vertices is not None:
        for vx, vy in _on_canvas(view, vertices).tolist():
            rect = pg.Rect(0, 0, 7, 7)
            rect.center = (round(vx), round(vy))
            pg.draw.rect(surface, COLOURS["background"], rect)
            pg.draw.rect(surface, COLOURS["vertex"], rect, 2)


def draw_walls(surface: Any, view: ViewTransform, walls: np.ndarray, width_px: int = 3) -> None:
    """Wall segments, ``width_px`` thick with rounded ends (so corners close)."""
    pg = import_pygame()
    colour = COLOURS["wall"]
    ends = view.to_screen(walls.reshape(-1, 2, 2)).tolist()
    for (ax, ay), (bx, by) in ends:
        pg.draw.line(surface, colour, (ax, ay), (bx, by), width_px)
        pg.draw.circle(surface, colour, (ax, ay), width_px / 2)
        pg.draw.circle(surface, colour, (bx, by), width_px / 2)


def draw_landmarks(surface: Any, view: ViewTransform, landmarks: np.ndarray) -> None:
    """Landmarks (beacons) as filled diamonds."""
    pg = import_pygame()
    d = 6
    for lx, ly in view.to_screen(landmarks).tolist():
        pg.draw.polygon(
            surface, COLOURS["landmark"], [(lx, ly - d), (lx + d, ly), (lx, ly + d), (lx - d, ly)]
        )


def draw_trail(surface: Any, view: ViewTransform, trail: np.ndarray, colour: Colour) -> None:
    """Past positions as a thin polyline."""
    if len(trail) >= 2:
        import_pygame().draw.lines(surface, colour, False, view.to_screen(trail).tolist(), 1)


def draw_beams(
    surface: Any,
    view: ViewTransform,
    pose: np.ndarray,
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
) -> None:
    """Scanner beams from ``pose``: hits in orange with a dot at the end, misses to max range
    in pale grey. All beams of a kind go into one ``pygame.draw.lines`` call (origin, end 1,
    origin, end 2, ...), so the cost barely grows with the beam count."""
    pg = import_pygame()
    if len(ranges) == 0:
        return
    miss = ~(np.isfinite(ranges) & (ranges < max_range))
    r = np.where(miss, max_range, ranges)
    a = pose[2] + angles
    ends = view.to_screen(pose[None, :2] + r[:, None] * np.stack([np.cos(a), np.sin(a)], axis=1))
    origin = view.to_screen(pose[:2])
    for sel, colour in ((miss, COLOURS["beam_miss"]), (~miss, COLOURS["beam_hit"])):
        k = int(sel.sum())
        if k == 0:
            continue
        seq = np.empty((2 * k, 2))
        seq[0::2] = origin
        seq[1::2] = ends[sel]
        pg.draw.lines(surface, colour, False, seq.tolist(), 1)
    hits = ends[~miss]
    if len(hits):
        offs = np.array([[dx, dy] for dx in (-1, 0, 1) for dy in (-1, 0, 1)], dtype=float)
        blend_pixels(surface, (hits[:, None, :] + offs).reshape(-1, 2), COLOURS["beam_end"], 1.0)


def arrow(
    surface: Any, start: tuple[float, float], angle: float, length: float, colour: Colour, w: int
) -> None:
    """A line from ``start`` [px] along world ``angle`` [rad], ``length`` [px], with a head."""
    pg = import_pygame()
    c, s = math.cos(angle), -math.sin(angle)  # screen y is down
    tip = (start[0] + c * length, start[1] + s * length)
    head = max(6.0, 0.3 * length)
    base = (tip[0] - c * head, tip[1] - s * head)
    side = (-s * head * 0.45, c * head * 0.45)
    pg.draw.line(surface, colour, start, base, w)
    pg.draw.polygon(
        surface,
        colour,
        [tip, (base[0] + side[0], base[1] + side[1]), (base[0] - side[0], base[1] - side[1])],
    )


def draw_robot(
    surface: Any,
    view: ViewTransform,
    pose: np.ndarray,
    length: float,
    width: float,
    body_offset: float,
    wheels: np.ndarray | None,
) -> None:
    """The true robot: filled body with outline, wheels on top (at least 2.5 x 5 px so they stay
    visible when zoomed out), a heading triangle at the front and a dot at the pose."""
    pg = import_pygame()
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = math.cos(th), math.sin(th)
    body = np.array([[x + body_offset * c, y + body_offset * s, th, length, width]])
    corners = view.to_screen(rotated_rectangles(body))[0].tolist()
    pg.draw.polygon(surface, COLOURS["robot_body"], corners)
    pg.draw.polygon(surface, COLOURS["robot_outline"], corners, 2)
    if wheels is not None and len(wheels):
        w = wheels.copy()
        w[:, 3] = np.maximum(w[:, 3], 5.0 / view.scale)
        w[:, 4] = np.maximum(w[:, 4], 2.5 / view.scale)
        for quad in view.to_screen(rotated_rectangles(w)).tolist():
            pg.draw.polygon(surface, COLOURS["wheel"], quad)
    front = body_offset + 0.5 * length
    tri = np.array(
        [
            [front, 0.0],
            [front - 0.4 * length, 0.3 * width],
            [front - 0.4 * length, -0.3 * width],
        ]
    )
    world = np.stack([x + c * tri[:, 0] - s * tri[:, 1], y + s * tri[:, 0] + c * tri[:, 1]], 1)
    pg.draw.polygon(surface, COLOURS["heading"], view.to_screen(world).tolist())
    pg.draw.circle(surface, COLOURS["robot_outline"], view.point(x, y), 2)


def draw_estimate(
    surface: Any,
    view: ViewTransform,
    pose: np.ndarray,
    cov: np.ndarray | None,
    arrow_length: float,
) -> None:
    """The estimate: translucent 95 % position ellipse with outline, a +-2 sigma heading wedge
    (two thin lines, clipped to +-pi) and a heading arrow ``arrow_length`` [m] (>= 18 px)."""
    pg = import_pygame()
    centre = view.point(float(pose[0]), float(pose[1]))
    colour = COLOURS["estimate"]
    length_px = max(18.0, view.length(arrow_length))
    if cov is not None and np.isfinite(cov).all():
        ring = view.to_screen(covariance_ellipse(pose[:2], cov[:2, :2]))
        lo, hi = np.floor(ring.min(axis=0)) - 2, np.ceil(ring.max(axis=0)) + 2
        lo = np.maximum(lo, 0)
        hi = np.minimum(hi, [view.width, view.height])
        size = hi - lo
        if (hi - lo).max() >= 3 and (size > 0).all():
            patch = pg.Surface((int(size[0]), int(size[1])), pg.SRCALPHA)
            local = (ring - lo).tolist()
            pg.draw.polygon(patch, (*colour, 40), local)
            surface.blit(patch, (int(lo[0]), int(lo[1])))
            pg.draw.lines(surface, colour, True, ring.tolist(), 2)
        sigma = math.sqrt(max(float(cov[2, 2]), 0.0))
        half = min(2.0 * sigma, math.pi)
        if half * length_px > 2.0:
            for side in (-half, half):
                a = float(pose[2]) + side
                end = (centre[0] + math.cos(a) * length_px, centre[1] - math.sin(a) * length_px)
                pg.draw.line(surface, COLOURS["estimate_wedge"], centre, end, 1)
    arrow(surface, centre, float(pose[2]), length_px, colour, 2)
    pg.draw.circle(surface, colour, centre, 3)


def draw_marker(surface: Any, view: ViewTransform, xy: np.ndarray, kind: str) -> None:
    """``kind`` 'target': ringed cross (look-ahead point); 'gps': an x (the latest fix)."""
    pg = import_pygame()
    px, py = view.point(float(xy[0]), float(xy[1]))
    if kind == "target":
        colour = COLOURS["target"]
        pg.draw.circle(surface, colour, (px, py), 6, 2)
        pg.draw.line(surface, colour, (px - 9, py), (px + 9, py), 1)
        pg.draw.line(surface, colour, (px, py - 9), (px, py + 9), 1)
    elif kind == "gps":
        colour = COLOURS["gps"]
        pg.draw.line(surface, colour, (px - 5, py - 5), (px + 5, py + 5), 2)
        pg.draw.line(surface, colour, (px - 5, py + 5), (px + 5, py - 5), 2)
    else:
        raise ValueError(f"marker kind must be 'target' or 'gps', got {kind!r}")


def draw_scale_bar(surface: Any, view: ViewTransform, font: Any | None) -> None:
    """A round-length bar (about 1/6 of the width) with its length in metres, bottom left."""
    pg = import_pygame()
    metres = nice_step(view.width / 6.0 / view.scale)
    px = view.length(metres)
    x0, y0 = 10, view.height - 12
    colour = COLOURS["text"]
    pg.draw.line(surface, colour, (x0, y0), (x0 + px, y0), 2)
    pg.draw.line(surface, colour, (x0, y0 - 4), (x0, y0 + 1), 2)
    pg.draw.line(surface, colour, (x0 + px, y0 - 4), (x0 + px, y0 + 1), 2)
    if font is not None:
        label = font.render(f"{metres:g} m", True, colour)
        surface.blit(label, (x0 + px + 5, y0 - label.get_height() + 4))


def draw_panel(
    surface: Any,
    font: Any,
    lines: Mapping[str, str] | list[tuple[str, Any]],
    corner: str = "top_left",
    swatches: list[tuple[Colour, str]] | None = None,
    columns: int = 1,
    opacity: int = 215,
) -> None:
    """A translucent white box of ``label: value`` text lines at a corner of the canvas.

    With ``swatches`` (colour, kind) per line, each line gets a small coloured sample first
    (a legend); kind is 'line', 'box' or 'dot'. Lines fill ``columns`` columns top to bottom.
    """
    pg = import_pygame()
    items = list(lines.items()) if isinstance(lines, Mapping) else list(lines)
    if not items:
        return
    rendered = [
        font.render(f"{k}: {v}" if v != "" else str(k), True, COLOURS["text"]) for k, v in items
    ]
    sw = 16 if swatches else 0
    pad, gap, col_gap = 6, 2, 10
    rows = -(-len(rendered) // columns)
    line_h = max(r.get_height() for r in rendered)
    col_w = [
        sw + max(r.get_width() for r in rendered[c * rows : (c + 1) * rows])
        for c in range(-(-len(rendered) // rows))
    ]
    box_w = sum(col_w) + col_gap * (len(col_w) - 1) + 2 * pad
    box_h = rows * (line_h + gap) - gap + 2 * pad
    box = pg.Surface((box_w, box_h), pg.SRCALPHA)
    box.fill((*COLOURS["panel"], opacity))
    pg.draw.rect(box, (120, 120, 120, 255), box.get_rect(), 1)
    for i, r in enumerate(rendered):
        col, row = divmod(i, rows)
        left = pad + sum(col_w[:col]) + col_gap * col
        top = pad + row * (line_h + gap)
        if swatches:
            colour, kind = swatches[i]
            mid = top + line_h // 2
            if kind == "line":
                pg.draw.line(box, colour, (left, mid), (left + 11, mid), 3)
            elif kind == "dot":
                pg.draw.circle(box, colour, (left + 5, mid), 3)
            else:
                pg.draw.rect(box, colour, pg.Rect(left, mid - 5, 11, 10))
        box.blit(r, (left + sw, top))
    w, h = surface.get_size()
    x = 8 if "left" in corner else w - box_w - 8
    y = 8 if "top" in corner else h - box_h - 8
    surface.blit(box, (x, y))

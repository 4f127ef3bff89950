"""A demo scene (square room, polyline path, robot, 300 particles, 16 beams) and its PNG.

``python -m mobrob_gym.render [OUT.png]`` writes it (default /tmp/mobrob_render_demo.png) and
prints the mean draw time. Everything random comes from a seeded Generator.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from mobrob_gym.rendering.palette import import_pygame
from mobrob_gym.rendering.renderer import Renderer
from mobrob_gym.rendering.scene import Scene

__all__ = ["demo_scene", "main", "ray_cast", "save_png"]

DEFAULT_PNG = "/tmp/mobrob_render_demo.png"


def ray_cast(
    origin: np.ndarray, angles: np.ndarray, walls: np.ndarray, max_range: float
) -> np.ndarray:
    """Ranges (B,) [m] from ``origin`` (2,) along world ``angles`` (B,) to the nearest wall
    segment (W, 4), ``max_range`` where none is hit. Vectorised over beams x walls."""
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)[:, None, :]  # (B, 1, 2)
    a, e = walls[None, :, :2], walls[None, :, 2:] - walls[None, :, :2]  # (1, W, 2)
    denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]  # (B, W)
    w = a - origin
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * e[..., 1] - w[..., 1] * e[..., 0]) / denom
        u = (w[..., 0] * d[..., 1] - w[..., 1] * d[..., 0]) / denom
    ok = (np.abs(denom) > 1e-12) & (t >= 0) & (u >= 0) & (u <= 1)
    return np.minimum(np.where(ok, t, np.inf).min(axis=1), max_range)


def _box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]]


def demo_scene(seed: int = 0, n_particles: int = 300, n_beams: int = 16) -> Scene:
    """An 8 m x 8 m room with a pillar, a zigzag path, a differential robot part-way along it,
    its MCL belief (``n_particles`` particles, ellipse) and ``n_beams`` scanner beams."""
    rng = np.random.default_rng(seed)
    walls = np.array(_box(0.0, 0.0, 8.0, 8.0) + _box(3.6, 1.9, 4.4, 2.6), dtype=float)
    landmarks = np.array([[0.4, 0.4], [7.6, 0.4], [7.6, 7.6], [0.4, 7.6]])
    vertices = np.array([[1.0, 1.0], [6.5, 1.0], [6.5, 4.0], [1.5, 4.0], [1.5, 6.8], [6.8, 6.8]])
    seg = np.diff(vertices, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    s_knots = np.concatenate([[0.0], np.cumsum(seg_len)])
    s = np.arange(0.0, s_knots[-1], 0.05)
    path = np.stack([np.interp(s, s_knots, vertices[:, i]) for i in (0, 1)], axis=1)

    # the robot on the third leg (heading west), slightly off the centre line
    i_robot = int(np.searchsorted(s, s_knots[2] + 2.2))
    pose = np.array([path[i_robot, 0], path[i_robot, 1] + 0.12, np.pi - 0.15])
    c, sn = np.cos(pose[2]), np.sin(pose[2])
    half_base = 0.19
    wheels = [
        (pose[0] - sn * side * half_base, pose[1] + c * side * half_base, pose[2], 0.16, 0.06)
        for side in (1.0, -1.0)
    ]
    cov = np.array([[0.030, 0.012, 0.0], [0.012, 0.012, 0.0], [0.0, 0.0, 0.015]])
    est = pose + np.array([0.10, -0.07, 0.08])
    particles = rng.multivariate_normal(est, cov, size=n_particles)
    dev = particles - est
    maha = np.einsum("ni,ij,nj->n", dev, np.linalg.inv(cov), dev)
    weights = np.exp(-0.5 * maha)
    weights /= weights.sum()

    max_range = 4.5
    beam_angles = np.linspace(-np.pi, np.pi, n_beams, endpoint=False)
    ranges = ray_cast(pose[:2], pose[2] + beam_angles, walls, max_range)
    ranges = np.where(ranges < max_range, ranges + rng.normal(0.0, 0.02, n_beams), ranges)

    trail = path[max(0, i_robot - 260) : i_robot + 1] + rng.normal(0.0, 0.01, (1, 2))
    drift = np.cumsum(rng.normal(0.0, 0.004, trail.shape), axis=0)
    i_target = min(i_robot + 20, len(path) - 1)
    ess = 1.0 / float(np.sum(weights**2))
    text = {
        "t": "12.35 s",
        "speed": "0.42 m/s",
        "cross-track": f"{0.12:+.3f} m",
        "loc. error": f"{float(np.hypot(*(est - pose)[:2])):.3f} m",
        "ESS": f"{ess:.0f} / {n_particles}",
    }
    return Scene(
        walls=walls,
        landmarks=landmarks,
        path_points=path,
        corridor=0.4,
        path_vertices=vertices,
        robot_pose=pose,
        robot_length=0.5,
        robot_width=0.32,
        robot_body_offset=0.05,
        wheels=wheels,
        estimate_pose=est,
        estimate_cov=cov,
        particles=particles,
        particle_weights=weights,
        scan_pose=pose,
        scan_ranges=ranges,
        scan_angles=beam_angles,
        scan_max_range=max_range,
        target=path[i_target],
        gps=pose[:2] + rng.normal(0.0, 0.15, 2),
        true_trail=trail,
        estimate_trail=trail + drift,
        text=text,
    )


def save_png(frame: np.ndarray, path: str) -> None:
    """Write an (H, W, 3) uint8 frame to ``path`` as PNG (through pygame)."""
    pg = import_pygame()
    pg.image.save(pg.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2))), path)


def main(argv: list[str] | None = None, n_frames: int = 200) -> int:
    """Render the demo scene to the PNG named in ``argv`` (and a followed close-up beside it,
    ``*_follow.png``) and print the mean draw time over ``n_frames`` frames."""
    args = sys.argv[1:] if argv is None else argv
    out = args[0] if args else DEFAULT_PNG
    scene = demo_scene()
    renderer = Renderer(600, 600)
    frame = renderer.draw(scene)
    n = max(1, n_frames)
    t0 = time.perf_counter()
    for _ in range(n):
        frame = renderer.draw(scene)
    per_frame = (time.perf_counter() - t0) / n
    save_png(frame, out)
    renderer.close()
    print(f"wrote {out}: {frame.shape[1]}x{frame.shape[0]} px, {per_frame * 1e3:.2f} ms/frame")
    follow = Renderer(600, 600, follow=True, view_size=2.5)
    stem = out[:-4] if out.lower().endswith(".png") else out
    save_png(follow.draw(scene), f"{stem}_follow.png")
    follow.close()
    print(f"wrote {stem}_follow.png (follow=True, view_size=2.5 m)")
    return 0

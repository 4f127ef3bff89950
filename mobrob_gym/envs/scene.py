"""What the env shows in a frame: a :class:`mobrob_gym.rendering.Scene` filled from its episode."""

from __future__ import annotations

from typing import Any

import numpy as np

from mobrob_gym.envs.episode_view import EpisodeView
from mobrob_gym.rendering.scene import Scene
from mobrob_gym.world.ground import CirclePatch, RectPatch

__all__ = ["Trails", "make_renderer", "make_scene"]


class Trails:
    """The true and the estimated positions of an episode, for the frame (the last ``limit``)."""

    def __init__(self, limit: int = 2000) -> None:
        self.limit = limit
        self.true: list[tuple[float, float]] = []
        self.estimate: list[tuple[float, float]] = []

    def record(self, true_pose: Any, estimate_pose: Any) -> None:
        """Add one step's true and estimated positions (x, y) [m]."""
        for trail, pose in ((self.true, true_pose), (self.estimate, estimate_pose)):
            trail.append((float(pose[0]), float(pose[1])))
            if len(trail) > self.limit:
                del trail[0]

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Both trails as (T, 2) arrays [m] (T = 0 before the first record)."""
        return (np.asarray(self.true, dtype=float).reshape(-1, 2),
                np.asarray(self.estimate, dtype=float).reshape(-1, 2))  # fmt: skip


def make_scene(view: EpisodeView, trails: tuple[Any, Any] = ((), ())) -> Scene:
    """The scene of an env's episode at its current step: its ``episode_view`` and the
    ``trails`` of true and estimated positions so far (two sequences of (x, y) [m])."""
    vehicle = view.vehicle
    spec = vehicle.spec
    path = view.path
    est = view.estimate
    readings = view.readings
    localiser = view.localiser
    particles = getattr(localiser, "particles", None)
    weights = getattr(localiser, "weights", None)
    wheel_len = 2.0 * spec.wheel_radius
    wheels = [(x, y, a, wheel_len, 0.35 * wheel_len) for x, y, a in vehicle.wheel_states()]
    scanner = view.sensors.scanner
    true_pose = np.asarray(view.true_pose, dtype=float)
    text = {
        "t": f"{view.t:5.1f} s",
        "speed": f"{view.speed:+.2f} m/s",
        "cross-track": f"{view.true_track.offset:+.3f} m",
        "loc. error": f"{view.localisation_error:.3f} m",
        "ESS": f"{est.ess_fraction:.2f}",
        "progress": f"{100 * view.progress_fraction:.0f} %",
    }
    true_trail, est_trail = (np.asarray(t, dtype=float) if len(t) else None for t in trails)
    world = view.world
    people = getattr(world, "people", None)
    clutter = getattr(world, "clutter", None)
    ground = getattr(world, "ground", None)
    circles, rects = _patches(ground.patches if ground is not None else ())
    has_scan = readings.ranges is not None
    return Scene(
        walls=view.map.walls,
        landmarks=view.map.landmarks,
        path_points=_path_points(path),
        path_closed=path.closed,
        corridor=path.corridor,
        path_vertices=path.vertices,
        map_walls=_map_walls(view),
        clutter_boxes=clutter.boxes if clutter is not None else None,
        clutter_circles=clutter.circles if clutter is not None else None,
        patch_circles=circles,
        patch_rects=rects,
        floor_mu=ground.mu if ground is not None and ground.mu > 0 else 0.8,
        people=_people(people),
        people_velocities=people.velocities if people is not None else None,
        robot_pose=true_pose,
        robot_length=spec.footprint_length,
        robot_width=spec.footprint_width,
        robot_body_offset=spec.footprint_offset,
        wheels=wheels,
        estimate_pose=np.asarray(est.pose, dtype=float),
        estimate_cov=np.asarray(est.cov, dtype=float),
        particles=particles,
        particle_weights=weights,
        scan_pose=true_pose if has_scan else None,
        scan_ranges=readings.ranges,
        scan_angles=scanner.beam_angles if has_scan else None,
        scan_max_range=scanner.config.max_range if scanner is not None else 0.0,
        scan_dropped=getattr(readings, "scan_dropped", None) if has_scan else None,
        gps=readings.gps,
        true_trail=true_trail,
        estimate_trail=est_trail,
        text=text,
    )


def _map_walls(view: EpisodeView) -> np.ndarray | None:
    """The localiser's walls when its map differs from the world's (the map error), else None."""
    loc = getattr(view, "localiser_map", None)
    if loc is None or loc is view.map:
        return None
    walls = np.asarray(loc.walls, dtype=float)
    world = np.asarray(view.map.walls, dtype=float)
    if walls.shape == world.shape and np.array_equal(walls, world):
        return None
    return walls


def _people(people: Any) -> np.ndarray | None:
    """The people's discs ``(P, 3)`` ``[x, y, r]`` [m], or None."""
    if people is None or len(people) == 0:
        return None
    return np.column_stack((people.positions, people.radii))


def _patches(patches: Any) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The ground's patches as ``(Q, 4)`` circles ``[x, y, r, mu]`` and ``(R, 5)`` rectangles
    ``[xmin, ymin, xmax, ymax, mu]`` (None where there are none)."""
    circles = [(p.x, p.y, p.radius, p.mu) for p in patches if isinstance(p, CirclePatch)]
    rects = [(p.xmin, p.ymin, p.xmax, p.ymax, p.mu) for p in patches if isinstance(p, RectPatch)]
    return (np.array(circles) if circles else None, np.array(rects) if rects else None)


_PATH_POINTS: dict[int, tuple[Any, np.ndarray]] = {}  # id(path) -> (path, its centre line)


def _path_points(path: Any) -> np.ndarray:
    """The path's centre line sampled every 5 cm [m] (cached for the last few paths)."""
    hit = _PATH_POINTS.get(id(path))
    if hit is not None and hit[0] is path:
        return hit[1]
    if len(_PATH_POINTS) >= 8:
        del _PATH_POINTS[next(iter(_PATH_POINTS))]
    points = path.sample(0.05)[1]
    _PATH_POINTS[id(path)] = (path, points)
    return points


def make_renderer(config: Any, mode: str, metadata: Any) -> Any:
    """The env's :class:`mobrob_gym.render.Renderer` for its :class:`EnvConfig` ``config``:
    ``render_size`` x ``render_size`` pixels [px], the ``render`` view, in render ``mode``
    at the env's ``metadata["render_fps"]`` [1/s]; the map's bounds are set per episode
    (``set_bounds``)."""
    from mobrob_gym.render import RenderConfig, Renderer

    size, fps = config.render_size, metadata["render_fps"]
    return Renderer.from_config(RenderConfig(size, size, fps, config.render), None, mode)

"""What the env shows in a frame: a :class:`mobrob_gym.rendering.Scene` filled from its state."""

from __future__ import annotations

from typing import Any

import numpy as np

from mobrob_gym.rendering.scene import Scene

__all__ = ["make_scene"]


def make_scene(env: Any) -> Scene:
    """The scene of ``env`` (a :class:`~mobrob_gym.envs.PathFollowEnv`) at its current step."""
    ep = env._episode
    vehicle = ep.world.vehicle
    spec = vehicle.spec
    path = ep.path
    if not hasattr(ep, "path_points"):
        ep.path_points = path.sample(0.05)[1]
    est = env._estimate
    readings = env._readings
    localiser = ep.localiser
    particles = getattr(localiser, "particles", None)
    weights = getattr(localiser, "weights", None)
    wheel_states = vehicle.wheel_states()
    wheel_len = 2.0 * spec.wheel_radius
    wheels = [(x, y, a, wheel_len, 0.35 * wheel_len) for x, y, a in wheel_states]
    scanner = ep.sensors.scanner
    true_pose = np.asarray(vehicle.pose, dtype=float)
    fields = env._info(False, False, False, {})
    text = {
        "t": f"{env._t:5.1f} s",
        "speed": f"{env._speed:+.2f} m/s",
        "cross-track": f"{fields['cross_track_error']:+.3f} m",
        "loc. error": f"{fields['localisation_error']:.3f} m",
        "ESS": f"{est.ess_fraction:.2f}",
        "progress": f"{100 * fields['progress']:.0f} %",
    }
    trails = env._trails
    return Scene(
        walls=ep.map.walls,
        landmarks=ep.map.landmarks,
        path_points=ep.path_points,
        path_closed=path.closed,
        corridor=path.corridor,
        path_vertices=path.vertices,
        robot_pose=true_pose,
        robot_length=spec.footprint_length,
        robot_width=spec.footprint_width,
        robot_body_offset=spec.footprint_offset,
        wheels=wheels,
        estimate_pose=np.asarray(est.pose, dtype=float),
        estimate_cov=np.asarray(est.cov, dtype=float),
        particles=particles,
        particle_weights=weights,
        scan_pose=true_pose if readings.ranges is not None else None,
        scan_ranges=readings.ranges,
        scan_angles=scanner.beam_angles if readings.ranges is not None else None,
        scan_max_range=scanner.config.max_range if scanner is not None else 0.0,
        gps=readings.gps,
        true_trail=np.asarray(trails[0]) if trails[0] else None,
        estimate_trail=np.asarray(trails[1]) if trails[1] else None,
        text=text,
    )

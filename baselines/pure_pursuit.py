"""Pure pursuit with regulated speed (after Nav2's Regulated Pure Pursuit, Macenski et al. 2023).

Each step:

1. lookahead ``L = clip(v * lookahead_time, min_lookahead, max_lookahead)`` [m] from the
   measured forward speed ``v`` (negative speeds count as 0), also capped by how far the path
   is known (the last ``path_ahead`` point);
2. the target is the point at arc length ``L`` from the robot's projection on the path,
   interpolated on the ``path_ahead`` polyline. Being found by arc length from the projection
   (not by stepping an index forward), it cannot run away from a stopped robot or along
   sparse waypoints (PythonRobotics issue 298): a stopped robot keeps its target at
   ``min_lookahead`` ahead, and the same observation always gives the same target;
3. the pursuit arc through the target has curvature ``kappa = 2 y / (x^2 + y^2)`` [1/m];
4. speed ``desired_speed``, scaled by ``r / regulated_min_radius`` when the arc radius ``r =
   1/|kappa|`` is tighter (not below ``min_speed``), and by the distance to the end within
   ``approach_distance`` (not below ``min_approach_speed``);
5. vehicles that turn on the spot rotate toward the target first when its bearing exceeds
   ``rotate_to_heading_min_angle`` (Nav2's ``use_rotate_to_heading``);
6. differential drive turns at ``omega = v * kappa``; steered vehicles steer
   ``delta = atan(L_axle * kappa)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.base import Controller, SpeedParams, regulated_speed
from baselines.geometry import interpolate, local_path
from mobrob_gym.config import check_in_range, check_nonneg, check_positive

__all__ = ["PurePursuit", "PurePursuitParams"]


@dataclass(frozen=True)
class PurePursuitParams(SpeedParams):
    """Parameters of :class:`PurePursuit` (``cruise_speed`` is Nav2's ``desired_linear_vel``)."""

    lookahead_time: float = 1.2  # lookahead distance per unit speed [s]
    min_lookahead: float = 0.3  # lookahead when slow or stopped [m]
    max_lookahead: float = 0.9  # longest lookahead [m]
    rotate_to_heading: bool = True  # turn on the spot toward a target far off the heading
    rotate_to_heading_min_angle: float = 0.8  # bearing that triggers it [rad]
    rotate_to_heading_speed: float = 1.5  # yaw rate while rotating on the spot [rad/s]
    rotate_gain: float = 3.0  # yaw rate per rad of bearing while rotating [1/s]

    def __post_init__(self) -> None:
        super().__post_init__()
        check_nonneg("lookahead_time", self.lookahead_time, "s")
        check_positive("min_lookahead", self.min_lookahead, "m")
        check_positive("max_lookahead", self.max_lookahead, "m")
        if self.max_lookahead < self.min_lookahead:
            raise ValueError(
                f"max_lookahead must be >= min_lookahead [m], got {self.max_lookahead!r} < "
                f"{self.min_lookahead!r}"
            )
        check_in_range(
            "rotate_to_heading_min_angle", self.rotate_to_heading_min_angle, 0.0, np.pi, "rad"
        )
        check_positive("rotate_to_heading_speed", self.rotate_to_heading_speed, "rad/s")
        check_positive("rotate_gain", self.rotate_gain, "1/s")


class PurePursuit(Controller):
    """Regulated pure pursuit (see the module docstring)."""

    name = "pure_pursuit"
    Params = PurePursuitParams

    def lookahead_target(self, fields: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Lookahead distances ``(n,)`` [m] and target points ``(n, 2)`` [m], robot frame."""
        p = self.params
        path = local_path(fields, p.behind)
        speed = np.maximum(fields["speed"], 0.0)
        lookahead = np.clip(speed * p.lookahead_time, p.min_lookahead, p.max_lookahead)
        lookahead = np.minimum(lookahead, np.maximum(path.end, 1e-3))
        target, _ = interpolate(path, lookahead)
        return lookahead, target

    def _act(self, fields: dict[str, np.ndarray]) -> np.ndarray:
        p = self.params
        path = local_path(fields, p.behind)
        _, target = self.lookahead_target(fields)
        x, y = target[:, 0], target[:, 1]
        kappa = 2.0 * y / np.maximum(x * x + y * y, 1e-6)
        v = regulated_speed(p, self.act.max_speed, path, fields["remaining"], kappa=kappa)
        action = self.act.from_curvature(v, kappa)
        if p.rotate_to_heading and self.act.can_turn_in_place:
            bearing = np.arctan2(y, x)
            rotate = np.abs(bearing) > p.rotate_to_heading_min_angle
            omega = np.clip(
                p.rotate_gain * bearing, -p.rotate_to_heading_speed, p.rotate_to_heading_speed
            )
            spin = self.act.action(np.zeros_like(v), omega)
            action = np.where(rotate[:, None], spin, action)
        return action

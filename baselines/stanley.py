"""The Stanley controller (Hoffmann, Tomlin, Montemerlo, Thrun 2007): front-axle cross-track
and heading error law.

With the *front point* ``F`` at ``front_distance`` [m] ahead of the vehicle's reference point
(robot frame ``(front_distance, 0)``), its projection on the path, the path heading there
relative to the robot ``psi_e`` [rad] and the signed distance ``e`` [m] of the path to the left
of ``F``, the steering angle is::

    delta = k_heading * psi_e + atan2(k * e, k_soft + v)

with ``v`` [m/s] the measured forward speed, clipped to the vehicle's steering limit.

What "front" is, per vehicle:

- ``tricycle_front`` and ``ackermann``: the steered axle, ``axle_length`` ahead of the fixed
  rear axle (the reference point); ``delta`` is the steering angle itself.
- ``tricycle_rear``: the steered wheel trails behind the fixed front axle, so the physical
  front axle does not steer. ``F`` is a *virtual* steered axle ``axle_length`` ahead of the
  reference point, the mirror image of the front-steered geometry: ``delta`` is taken as the
  direction of travel of ``F``, i.e. the curvature ``tan(delta) / axle_length``, which the
  rear wheel realises with the opposite steering angle (the actuation handles the sign).
- ``differential``: ``F`` is a virtual point ``front_distance`` ahead; the curvature
  ``tan(delta) / front_distance`` becomes the yaw rate ``omega = v_cmd * curvature``.

``front_distance = None`` takes the vehicle's axle length (wheel base for differential).
The speed is the shared regulated speed (:class:`~baselines.base.SpeedParams`), reduced by
``speed_gain`` per rad of heading error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.base import Controller, SpeedParams, regulated_speed
from baselines.geometry import interpolate, local_path, project
from mobrob_gym.angles import wrap_angle
from mobrob_gym.config import check_in_range, check_nonneg, check_positive

__all__ = ["Stanley", "StanleyParams"]


@dataclass(frozen=True)
class StanleyParams(SpeedParams):
    """Parameters of :class:`Stanley` (plus ``SpeedParams``)."""

    k: float = 1.5  # cross-track gain [1/s]
    k_soft: float = 0.3  # softening speed (keeps the law finite when stopped) [m/s]
    k_heading: float = 1.0  # heading-error gain [-]
    front_distance: float | None = None  # reference point to front point [m]; None: axle
    max_delta: float = 1.2  # steering-angle clamp of the law (differential drive) [rad]
    speed_gain: float = 0.8  # relative speed reduction per rad of heading error [1/rad]
    steer_speed_floor: float = 0.1  # least speed used for the differential yaw rate [m/s]

    def __post_init__(self) -> None:
        super().__post_init__()
        check_nonneg("k", self.k, "1/s")
        check_positive("k_soft", self.k_soft, "m/s")
        check_nonneg("k_heading", self.k_heading, "-")
        if self.front_distance is not None:
            check_positive("front_distance", self.front_distance, "m")
        check_in_range("max_delta", self.max_delta, 0.01, 1.5, "rad")
        check_nonneg("speed_gain", self.speed_gain, "1/rad")
        check_positive("steer_speed_floor", self.steer_speed_floor, "m/s")


class Stanley(Controller):
    """Stanley's front-axle law (see the module docstring)."""

    name = "stanley"
    Params = StanleyParams

    @property
    def front_distance(self) -> float:
        """The distance [m] from the reference point to the front point."""
        fd = self.params.front_distance
        return float(fd) if fd is not None else self.act.length

    def _act(self, fields: dict[str, np.ndarray]) -> np.ndarray:
        p = self.params
        path = local_path(fields, p.behind)
        n = path.end.shape[0]
        lf = self.front_distance
        front = np.stack([np.full(n, lf), np.zeros(n)], axis=-1)
        s_front, _, offset = project(path, front)
        _, psi = interpolate(path, s_front)  # path heading at the front projection
        psi = wrap_angle(psi)
        speed = np.maximum(fields["speed"], 0.0)
        delta = p.k_heading * psi + np.arctan2(-p.k * offset, p.k_soft + speed)
        limit = min(self.act.max_turn, p.max_delta) if self.act.steered else p.max_delta
        delta = np.clip(delta, -limit, limit)
        kappa = np.tan(delta) / lf
        v = regulated_speed(p, self.act.max_speed, path, fields["remaining"])
        v = np.maximum(v * (1.0 - p.speed_gain * np.abs(psi)), p.min_speed)
        if self.act.steered:
            # with front_distance = axle_length this steers exactly delta
            return self.act.from_curvature(v, kappa)
        return self.act.action(v, np.maximum(v, p.steer_speed_floor) * kappa)

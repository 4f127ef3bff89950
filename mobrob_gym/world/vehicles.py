"""The four vehicle kinds, their parameters, and ``make_vehicle``.

======================  ===========================================  ====================
kind                    wheels                                       command (v, turn)
======================  ===========================================  ====================
``differential``        2 driven (own motors), 1 swivel caster       v [m/s], yaw rate [rad/s]
``tricycle_front``      1 steered driven wheel ahead of the fixed    v [m/s], steering [rad]
                        axle, 2 passive wheels on that axle
``tricycle_rear``       the same with the steered wheel behind       v [m/s], steering [rad]
``ackermann``           2 rear driven wheels, one motor each (an     v [m/s], virtual
                        electronic differential: each rear wheel's   (bicycle) steering [rad]
                        speed setpoint follows the turning radius);
                        2 passive front wheels in Ackermann geometry
======================  ===========================================  ====================

``v`` is always the forward speed of the odometry reference point (axle midpoint /
centre of the fixed axle / rear-axle centre; see :mod:`mobrob_gym.world.kinematics`). Steering
goes through a rate-limited servo; its angle is what odometry reads. Vehicle frame: x forward,
y to the left, origin at the reference point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from mobrob_gym.config import check_finite, check_positive, closest_key_hint, from_mapping
from mobrob_gym.world.kinematics import (
    AckermannOdometry,
    DiffDriveOdometry,
    TricycleOdometry,
    _ackermann_wheel_angles_float,
)
from mobrob_gym.world.vehicle_base import Vehicle, VehicleSpec
from mobrob_gym.world.wheels import DriveParams, Wheel

__all__ = [
    "VEHICLE_KINDS",
    "AckermannParams",
    "AckermannVehicle",
    "DifferentialParams",
    "DifferentialVehicle",
    "TricycleParams",
    "TricycleVehicle",
    "make_vehicle",
]

VEHICLE_KINDS = ("differential", "tricycle_front", "tricycle_rear", "ackermann")

_UNITS = {
    "mass": "kg",
    "wheel_base": "m",
    "axle_distance": "m",
    "track_width": "m",
    "caster_x": "m",
    "cog_x": "m",
    "cog_from_fixed_axle": "m",
    "cog_from_rear": "m",
    "length": "m",
    "width": "m",
    "footprint_offset": "m",
    "max_speed": "m/s",
    "max_yaw_rate": "rad/s",
    "max_steer": "rad",
    "max_steer_rate": "rad/s",
}
_POSITIVE = {
    "mass",
    "wheel_base",
    "axle_distance",
    "track_width",
    "length",
    "width",
    "max_speed",
    "max_yaw_rate",
    "max_steer",
    "max_steer_rate",
}


def _validate(params: Any) -> None:
    """Finite everywhere; positive where physical sizes demand it; a DriveParams inside."""
    for f in fields(params):
        value = getattr(params, f.name)
        if f.name == "drive":
            if not isinstance(value, DriveParams):
                raise ValueError(f"drive must be a DriveParams, got {value!r}")
        elif f.name in _POSITIVE:
            check_positive(f.name, value, _UNITS[f.name])
        else:
            check_finite(f.name, value, _UNITS.get(f.name, "-"))
    steer = getattr(params, "max_steer", None)
    if steer is not None and steer >= 1.2:
        raise ValueError(f"max_steer must be < 1.2 [rad] (about 69 deg), got {steer!r}")


@dataclass(frozen=True)
class DifferentialParams:
    """Differential drive ("tank"): a small indoor robot, 4 kg, 0.42 x 0.36 m."""

    mass: float = 4.0  # [kg] total, wheels included
    wheel_base: float = 0.30  # [m] S, distance between the driven wheels' contact points
    caster_x: float = -0.20  # [m] caster contact point behind the axle (vehicle frame)
    cog_x: float = -0.04  # [m] centre of gravity (vehicle frame; caster carries 20 %)
    length: float = 0.42  # [m] footprint
    width: float = 0.36  # [m] footprint
    footprint_offset: float = -0.05  # [m] x of the footprint centre
    max_speed: float = 1.0  # [m/s]
    max_yaw_rate: float = 3.0  # [rad/s]
    drive: DriveParams = field(default_factory=DriveParams)

    def __post_init__(self) -> None:
        _validate(self)


@dataclass(frozen=True)
class TricycleParams:
    """Tricycle (front- or rear-steered): one steered driven wheel, a fixed passive axle.

    The footprint is centred between the axle and the steered wheel.
    """

    mass: float = 4.0  # [kg]
    axle_distance: float = 0.30  # [m] l, fixed axle to the steered wheel
    track_width: float = 0.30  # [m] between the two passive wheels
    cog_from_fixed_axle: float = 0.10  # [m] toward the steered wheel (it carries 1/3)
    length: float = 0.46  # [m] footprint
    width: float = 0.36  # [m] footprint
    max_speed: float = 1.0  # [m/s]
    max_steer: float = 0.6  # [rad] (34 deg)
    max_steer_rate: float = 2.0  # [rad/s] steering servo
    drive: DriveParams = field(default_factory=DriveParams)

    def __post_init__(self) -> None:
        _validate(self)


@dataclass(frozen=True)
class AckermannParams:
    """Ackermann car-like robot: rear-wheel drive (two motors), steered front wheels."""

    mass: float = 5.0  # [kg]
    wheel_base: float = 0.32  # [m] l, rear to front axle
    track_width: float = 0.26  # [m] d, between the wheels of an axle
    cog_from_rear: float = 0.14  # [m] centre of gravity ahead of the rear axle
    length: float = 0.46  # [m] footprint, centred between the axles
    width: float = 0.32  # [m] footprint
    max_speed: float = 1.0  # [m/s]
    max_steer: float = 0.55  # [rad] virtual steering angle (31.5 deg)
    max_steer_rate: float = 2.0  # [rad/s] steering servo
    drive: DriveParams = field(default_factory=DriveParams)

    def __post_init__(self) -> None:
        _validate(self)


class DifferentialVehicle(Vehicle):
    """Two driven wheels and a caster; ``(v, omega)`` -> wheel speeds ``(v ± omega S/2)/r``."""

    kind = "differential"

    def __init__(self, params: DifferentialParams) -> None:
        p = params
        d = p.drive
        half = 0.5 * p.wheel_base
        self.right = Wheel("right", "driven", 0.0, -half, d)
        self.left = Wheel("left", "driven", 0.0, half, d)
        caster = Wheel("caster", "caster", p.caster_x, 0.0, d)
        spec = VehicleSpec(
            kind=self.kind,
            wheel_base=p.wheel_base,
            track_width=p.wheel_base,
            wheel_radius=d.wheel_radius,
            max_speed=p.max_speed,
            max_turn=p.max_yaw_rate,
            max_steer_rate=0.0,
            can_turn_in_place=True,
            min_turn_radius=0.0,
            footprint_length=p.length,
            footprint_width=p.width,
            footprint_offset=p.footprint_offset,
        )
        super().__init__(
            spec, p, [self.right, self.left, caster], DiffDriveOdometry(p.wheel_base), p.mass,
            p.cog_x, d,
        )  # fmt: skip

    def _wheel_targets(self) -> list[float]:
        r = self.spec.wheel_radius
        half = 0.5 * self.spec.wheel_base
        v = self.v_command
        om = self.turn_command
        return [(v + om * half) / r, (v - om * half) / r]

    def read_increments(self) -> np.ndarray:
        """``(d_right [m], d_left [m])`` from the encoders."""
        return np.array([self.right.read_distance(), self.left.read_distance()])


def _steered_spec(
    kind: str, p: TricycleParams | AckermannParams, base: float, footprint_offset: float
) -> VehicleSpec:
    """The spec of a steered kind: ``base`` [m] is l (axle to steered wheel / axle to axle),
    ``footprint_offset`` [m] the x of the footprint centre; the rest comes from ``p``."""
    return VehicleSpec(
        kind=kind,
        wheel_base=base,
        track_width=p.track_width,
        wheel_radius=p.drive.wheel_radius,
        max_speed=p.max_speed,
        max_turn=p.max_steer,
        max_steer_rate=p.max_steer_rate,
        can_turn_in_place=False,
        min_turn_radius=base / math.tan(p.max_steer),
        footprint_length=p.length,
        footprint_width=p.width,
        footprint_offset=footprint_offset,
    )


class TricycleVehicle(Vehicle):
    """Steered driven wheel at distance l ahead (front) or behind (rear) of a passive axle.

    The drive wheel's setpoint is ``v / cos(alpha) / r`` (``alpha`` the measured steering), so
    that the reference point moves at ``v``.
    """

    def __init__(self, params: TricycleParams, rear_steered: bool) -> None:
        p = params
        d = p.drive
        sign = -1.0 if rear_steered else 1.0
        self.kind = "tricycle_rear" if rear_steered else "tricycle_front"
        self.rear_steered = rear_steered
        self.steer_wheel = Wheel("steer", "driven", sign * p.axle_distance, 0.0, d, steered=True)
        half = 0.5 * p.track_width
        passive = [
            Wheel("fixed_right", "passive", 0.0, -half, d),
            Wheel("fixed_left", "passive", 0.0, half, d),
        ]
        spec = _steered_spec(self.kind, p, p.axle_distance, sign * 0.5 * p.axle_distance)
        super().__init__(
            spec, p, [self.steer_wheel, *passive],
            TricycleOdometry(p.axle_distance, rear_steered=rear_steered), p.mass,
            sign * p.cog_from_fixed_axle, d,
        )  # fmt: skip

    def _set_wheel_angles(self) -> None:
        self.steer_wheel.set_angle(self.steering_angle)

    def _wheel_targets(self) -> list[float]:
        return [self.v_command / (self.steer_wheel.cos_a * self.spec.wheel_radius)]

    def read_increments(self) -> np.ndarray:
        """``(d_steer [m], steer_angle [rad])``: steered-wheel encoder, mean servo angle."""
        return np.array([self.steer_wheel.read_distance(), self._mean_steer()])


class AckermannVehicle(Vehicle):
    """Rear-wheel drive with one motor per rear wheel; front wheels in Ackermann geometry.

    Rear setpoints ``v (1 ± (d/2) tan(delta) / l) / r`` (right +, left -), from the measured
    virtual steering angle ``delta``; the front wheels' angles from
    :func:`~mobrob_gym.world.kinematics.ackermann_wheel_angles`.
    """

    kind = "ackermann"

    def __init__(self, params: AckermannParams) -> None:
        p = params
        d = p.drive
        half = 0.5 * p.track_width
        self.rear_right = Wheel("rear_right", "driven", 0.0, -half, d)
        self.rear_left = Wheel("rear_left", "driven", 0.0, half, d)
        self.front_right = Wheel("front_right", "passive", p.wheel_base, -half, d, steered=True)
        self.front_left = Wheel("front_left", "passive", p.wheel_base, half, d, steered=True)
        spec = _steered_spec(self.kind, p, p.wheel_base, 0.5 * p.wheel_base)
        wheels = [self.rear_right, self.rear_left, self.front_right, self.front_left]
        super().__init__(
            spec, p, wheels, AckermannOdometry(p.wheel_base), p.mass, p.cog_from_rear, d
        )

    def _set_wheel_angles(self) -> None:
        left, right = _ackermann_wheel_angles_float(
            self.steering_angle, self.spec.wheel_base, 0.5 * self.spec.track_width
        )
        self.front_left.set_angle(left)
        self.front_right.set_angle(right)

    def _wheel_targets(self) -> list[float]:
        s = self.spec
        k = 0.5 * s.track_width * math.tan(self.steering_angle) / s.wheel_base
        base = self.v_command / s.wheel_radius
        return [base * (1.0 + k), base * (1.0 - k)]

    def read_increments(self) -> np.ndarray:
        """``(d_rear_right [m], d_rear_left [m], steer_angle [rad])``."""
        return np.array(
            [self.rear_right.read_distance(), self.rear_left.read_distance(), self._mean_steer()]
        )


_PARAMS = {
    "differential": DifferentialParams,
    "tricycle_front": TricycleParams,
    "tricycle_rear": TricycleParams,
    "ackermann": AckermannParams,
}


def make_vehicle(kind: str, params: Any = None) -> Vehicle:
    """Build a vehicle of ``kind`` (one of :data:`VEHICLE_KINDS`).

    ``params`` is None (defaults), the kind's params dataclass, or a mapping of its fields
    (nested ``drive`` / ``drive.motor`` mappings allowed).
    """
    if kind not in _PARAMS:
        raise ValueError(f"unknown vehicle kind {kind!r}" + closest_key_hint(kind, _PARAMS))
    cls = _PARAMS[kind]
    if params is not None and not isinstance(params, cls | Mapping):
        raise ValueError(
            f"params for {kind!r} must be a {cls.__name__} or a mapping, got "
            f"{type(params).__name__}"
        )
    p = from_mapping(cls, params, where=kind)
    if kind == "differential":
        return DifferentialVehicle(p)
    if kind == "ackermann":
        return AckermannVehicle(p)
    return TricycleVehicle(p, rear_steered=kind == "tricycle_rear")

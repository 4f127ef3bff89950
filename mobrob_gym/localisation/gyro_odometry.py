"""Gyro-aided odometry: the encoders give the distance, the gyro gives the heading change.

Wheel odometry's heading is its weakest part: a wheel that slips, a wheel radius that is off
by a percent or an effective wheelbase that differs from the nominal one turn straight into
heading error, and heading error grows into position error with the distance driven
(Borenstein & Feng 1996, "Measurement and correction of systematic odometry errors in mobile
robots", IEEE T-RA 12(6); the same authors' "Gyrodometry" paper, ICRA 1996, fuses a gyro for
this reason). Indoor robots therefore take the yaw change from a MEMS gyro and the distance
from the encoders: ROS ``robot_localization`` setups fuse the IMU's yaw rate and the wheels'
forward speed, for one.

:func:`gyro_increments` rewrites one step's encoder increments so that the vehicle's own
odometry equations reproduce the **forward travel of the encoders** and the **heading change
of the gyro**. Every localiser (dead reckoning, EKF, MCL, compiled or not) then runs its usual
motion model on these increments, unchanged. The rewrite per model, with ``dtheta`` the gyro's
heading change [rad] over the step:

- differential drive (wheel base ``S``): ``dU_F = (dU_R + dU_L)/2`` is kept and
  ``dU_R, dU_L = dU_F ± S dtheta / 2``, so ``(dU_R - dU_L)/S = dtheta``;
- tricycle (axle distance ``l``, sign ``s = -1`` when steered at the back): the forward travel
  ``f = dU cos(alpha)`` is kept and ``dU sin(alpha) = s l dtheta``, i.e.
  ``dU = sign(f) hypot(f, l dtheta)``, ``alpha = atan2(s l dtheta sign(f), |f|)``;
- Ackermann (wheelbase ``l``): the rear travel ``d = (dU_RR + dU_RL)/2`` is kept and
  ``d tan(delta) = l dtheta``, so ``delta = atan(l dtheta / d)``, clipped to
  ``±max_virtual_steer``; with the wheels at rest (``d = 0``) nothing can turn the car and the
  encoders' increments are kept.

Pure functions of numpy arrays; no random draws (the gyro's noise is in its reading).

**What the localisers run** (``LocaliserConfig.use_gyro``) is the equivalent unicycle form:
every stock model moves the pose by ``theta += dtheta; (x, y) += forward (cos, sin)(theta)``,
so the rewritten increments move exactly like the increments ``(forward, dtheta)`` of
:class:`GyroOdometry`. The localisers predict on those, because only that form lets the
motion noise say what gyro-aided odometry is: the forward travel as uncertain as the
encoders' (``a_rel |forward| + a_abs``), the turn as uncertain as the gyro's integrated rate
(``gyro_abs + gyro_rel |dtheta|``), independently. Noise on the rewritten wheel distances of a
differential drive would put the wheels' large heading noise back (their difference over the
wheel base). :func:`encoder_motion` gives ``(forward, dtheta)`` of a step's encoder
increments (any model of that form); with the gyro, ``dtheta`` is replaced by the gyro's.
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import kernel
from mobrob_gym.world.kinematics import (
    MOTION_UNICYCLE,
    AckermannOdometry,
    DiffDriveOdometry,
    OdometryModel,
    TricycleOdometry,
    _advance,
    move_poses,
)

__all__ = ["MAX_VIRTUAL_STEER", "GyroOdometry", "encoder_forward", "encoder_motion",
           "gyro_increments"]  # fmt: skip

MAX_VIRTUAL_STEER = 1.2  # [rad] bound on a rewritten Ackermann angle (tan grows without bound)


def gyro_increments(model: OdometryModel, increments: np.ndarray, dtheta: float) -> np.ndarray:
    """Encoder ``increments`` (k,) rewritten so that ``model`` turns by ``dtheta`` [rad].

    The forward travel of the result equals the encoders' (see the module docstring); the
    heading change equals ``dtheta`` (exactly for differential drive and the tricycle, and for
    Ackermann while the angle stays within ``MAX_VIRTUAL_STEER``). Returns a new float64
    array; ``increments`` is not modified.

    Raises:
        TypeError: for an odometry model this function does not know (a subclass that moves
            differently must provide its own rewrite).
        ValueError: for a non-finite ``dtheta`` or increments of the wrong length.
    """
    inc = np.array(increments, dtype=np.float64).reshape(-1)
    if inc.shape != (model.n_increments,):
        raise ValueError(
            f"increments must have shape ({model.n_increments},) for {model.increment_names}, "
            f"got {np.shape(increments)}"
        )
    dtheta = float(dtheta)
    if not math.isfinite(dtheta):
        raise ValueError(f"dtheta must be finite [rad], got {dtheta}")
    kind = type(model)
    if kind is DiffDriveOdometry:
        forward = 0.5 * (inc[0] + inc[1])
        half = 0.5 * model.wheel_base * dtheta
        inc[0] = forward + half
        inc[1] = forward - half
    elif kind is TricycleOdometry:
        sign = -1.0 if model.rear_steered else 1.0
        forward = inc[0] * math.cos(inc[1])
        lateral = sign * model.axle_distance * dtheta  # = dU sin(alpha)
        direction = -1.0 if forward < 0.0 else 1.0
        inc[0] = direction * math.hypot(forward, lateral)
        inc[1] = math.atan2(direction * lateral, abs(forward))
    elif kind is AckermannOdometry:
        forward = 0.5 * (inc[0] + inc[1])
        if forward != 0.0:
            delta = math.atan(model.wheelbase * dtheta / forward)
            inc[2] = min(max(delta, -MAX_VIRTUAL_STEER), MAX_VIRTUAL_STEER)
    else:
        raise TypeError(
            f"gyro_increments knows DiffDriveOdometry, TricycleOdometry and AckermannOdometry, "
            f"got {kind.__name__}: give a subclass its own rewrite or set localiser.use_gyro "
            "to false"
        )
    return inc


class GyroOdometry(OdometryModel):
    """Gyro-aided odometry in unicycle form: increments ``(forward [m], dtheta [rad])``.

    ``theta += dtheta``, then ``(x, y) += forward (cos, sin)(theta)``: the motion of every
    stock vehicle model (see the module docstring), with the turn taken from the gyro.
    Compiled like the stock models (``MOTION_UNICYCLE``).
    """

    increment_names = ("forward", "dtheta")
    increment_kinds = ("distance", "angle")

    def _step(self, poses, forward, dtheta):
        return _advance(poses, forward, dtheta)

    def compiled_motion(self) -> tuple[int, float, float] | None:
        if type(self) is not GyroOdometry:
            return None
        return MOTION_UNICYCLE, 1.0, 0.0


_ORIGIN = np.zeros(3)


def encoder_motion(model: OdometryModel, increments: np.ndarray) -> tuple[float, float]:
    """``(forward [m], dtheta [rad])`` of one step's encoder ``increments`` (k,) through
    ``model``: the heading change and the travel along the new heading (``x cos(dtheta) + y
    sin(dtheta)`` of the step from the origin; exact for models of the stock form)."""
    x, y, th = (float(v) for v in model.propagate(_ORIGIN, increments))
    return x * math.cos(th) + y * math.sin(th), th


@kernel
def encoder_forward(inc, model, c0, c1):  # pragma: no cover - compiled
    """:func:`encoder_motion`'s forward travel [m] for a stock model's compiled motion
    ``(model, c0, c1)`` (``model.compiled_motion()``): ``propagate`` from the origin
    (:func:`~mobrob_gym.world.kinematics.move_poses`), then ``x cos(theta) + y sin(theta)``,
    the same arithmetic, so the same float."""
    origin = np.zeros((1, 3))
    out = np.empty((1, 3))
    move_poses(origin, inc.reshape(1, inc.shape[0]), model, c0, c1, out)
    th = out[0, 2]
    return out[0, 0] * math.cos(th) + out[0, 1] * math.sin(th)

"""The vehicle base class: pymunk body, wheels, steering servo and the wheel-ground contact.

Top-down physics (no gravity in the pymunk space; the floor is implicit). Every substep
:meth:`Vehicle.apply_forces` computes, per wheel, the friction force the floor exerts and sets
the body's total force and torque (pymunk clears them after each step):

1. **Motors.** Each driven wheel's spin ``omega`` [rad/s] is advanced by its DC-motor torque
   (back-EMF and viscous drag implicit; see :mod:`mobrob_gym.world.wheels`).
2. **Contact** as velocity constraints solved with impulses, the way rigid-body engines solve
   friction (sequential impulses with warm starting): for each wheel, in the wheel's frame, the
   contact-point velocity gives the longitudinal slip velocity ``v_long - omega * r`` (driven
   wheels; passive wheels roll freely and have none) and the lateral velocity ``v_lat``. The
   impulse that would cancel each within this substep follows from the effective mass at the
   contact point (body mass and moment, plus the wheel's spin inertia for the slip row); the
   accumulated impulse of last substep is applied first (warm start), then one corrective
   pass. The wheel's total impulse is clamped to the friction circle ``|P| <= mu * N * dt``
   (``N`` the wheel's static normal load from the mass distribution, ``mu`` the floor's
   friction at the wheel). No stiff springs: the solve is unconditionally stable at any dt.
3. The body's velocity change predicted by the impulses is handed to pymunk as one force
   and one torque (which also lets pymunk resolve wall contacts on top).

Slip is not added, it emerges: when the impulse a wheel needs exceeds ``mu * N * dt`` the
wheel skids sideways (fast sharp turn on a slippery floor), spins (hard acceleration; a wall)
or locks (hard braking), and its encoder no longer matches the body's motion.

The vehicle's pose ``(x, y, theta)`` is that of the odometry reference point of the kind (see
:mod:`mobrob_gym.world.kinematics`), at ``cog_x`` behind the centre of gravity, which is the
pymunk body's origin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pymunk

from mobrob_gym.angles import wrap_angle
from mobrob_gym.world.contact import N_STATE, contact_on_floor, contact_substep
from mobrob_gym.world.kinematics import OdometryModel
from mobrob_gym.world.wheels import DriveParams, Wheel

if TYPE_CHECKING:
    from mobrob_gym.world.ground import Ground

__all__ = ["COLLISION_ROBOT", "GRAVITY", "Vehicle", "VehicleSpec", "clip_action"]

try:  # Direct chipmunk calls skip pymunk's Body property layer (they run every substep).
    from pymunk._chipmunk_cffi import lib as _cp

    _get_angle = _cp.cpBodyGetAngle
    _get_pos = _cp.cpBodyGetPosition
    _get_ang_vel = _cp.cpBodyGetAngularVelocity
    _get_vel = _cp.cpBodyGetVelocity
    _set_force = _cp.cpBodySetForce
    _set_torque = _cp.cpBodySetTorque

    def _handle(body: pymunk.Body):
        return body._body

except (ImportError, AttributeError):  # pragma: no cover - a pymunk without the cffi layout

    def _handle(body: pymunk.Body):
        return body

    def _get_angle(b):
        return b.angle

    def _get_ang_vel(b):
        return b.angular_velocity

    def _get_vel(b):
        return b.velocity

    def _get_pos(b):
        return b.position

    def _set_force(b, f):
        b.force = f

    def _set_torque(b, t):
        b.torque = t


GRAVITY = 9.81  # [m/s^2] for the static wheel loads
_NO_MU = np.zeros(0)  # contact_substep's mu_rows when one friction holds for every wheel
COLLISION_ROBOT = 1  # pymunk collision_type of the robot's shape


def clip_action(action: Any) -> tuple[float, float]:
    """An action ``[speed, turn]`` checked and clipped into [-1, 1]: the one check of an action
    (the env's ``step``, :meth:`Vehicle.command_from_action`). Not 2 values, NaN or inf raise
    ``ValueError``."""
    if type(action) is np.ndarray and action.shape == (2,):  # the usual case, no copies
        a0 = float(action[0])
        a1 = float(action[1])
    else:
        try:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"action must be 2 numbers (speed, turn), got {action!r}") from None
        if a.shape != (2,):
            raise ValueError(f"action must have 2 values (speed, turn), got shape {a.shape}")
        a0 = float(a[0])
        a1 = float(a[1])
    if not (math.isfinite(a0) and math.isfinite(a1)):
        raise ValueError(f"action must be finite, got {[a0, a1]} (NaN or inf)")
    a0 = -1.0 if a0 < -1.0 else (1.0 if a0 > 1.0 else a0)
    a1 = -1.0 if a1 < -1.0 else (1.0 if a1 > 1.0 else a1)
    return a0, a1


@dataclass(frozen=True)
class VehicleSpec:
    """What a controller, renderer or localiser needs to know about a vehicle.

    Attributes:
        kind: ``differential``, ``tricycle_front``, ``tricycle_rear`` or ``ackermann``.
        wheel_base: [m] differential: S, the distance between the two driven wheels (the
            odometry's wheel base); the others: l, the distance between the axles (fixed axle to the
            steered wheel, or rear to front axle).
        track_width: [m] lateral distance between the two wheels of an axle.
        wheel_radius: [m].
        max_speed: [m/s] largest commanded forward speed of the reference point.
        max_turn: [rad/s] largest yaw-rate command (differential) or [rad] largest steering
            angle (the others).
        max_steer_rate: [rad/s] steering servo rate limit (0 for differential: no steering).
        can_turn_in_place: True only for differential drive.
        min_turn_radius: [m] of the reference point at full lock (0 for differential).
        footprint_length, footprint_width: [m] the body rectangle (rendering and collision).
        footprint_offset: [m] x of the rectangle's centre in the vehicle frame.
    """

    kind: str
    wheel_base: float  # [m]
    track_width: float  # [m]
    wheel_radius: float  # [m]
    max_speed: float  # [m/s]
    max_turn: float  # [rad/s] or [rad]
    max_steer_rate: float  # [rad/s]
    can_turn_in_place: bool
    min_turn_radius: float  # [m]
    footprint_length: float  # [m]
    footprint_width: float  # [m]
    footprint_offset: float  # [m]


def _static_loads(points: list[tuple[float, float]], cog_x: float, mass: float) -> list[float]:
    """Static normal loads [N] on the support points (x, y) [m] for a CoG at (cog_x, 0).

    Equilibrium of force and both tilting moments; with four supports the minimum-norm
    solution (left/right symmetric for a symmetric layout).
    """
    pts = np.asarray(points, dtype=float)
    a = np.vstack([np.ones(len(pts)), pts[:, 0] - cog_x, pts[:, 1]])
    b = np.array([mass * GRAVITY, 0.0, 0.0])
    loads, *_ = np.linalg.lstsq(a, b, rcond=None)
    if not np.allclose(a @ loads, b, atol=1e-9 * mass * GRAVITY) or np.any(loads <= 0.0):
        raise ValueError(
            f"centre of gravity at x={cog_x} [m] must lie strictly inside the wheels' support "
            f"polygon {pts.tolist()} [m] (loads would be {loads.round(3).tolist()} [N]); "
            "move it between the axles"
        )
    return [float(v) for v in loads]


class Vehicle:
    """A wheeled robot: a pymunk body, its wheels, motors, encoders and steering servo.

    Built by :func:`mobrob_gym.world.make_vehicle`; subclasses map commands to wheel speeds.
    Per control step the world calls :meth:`control_update`; per physics substep
    :meth:`apply_forces`. ``read_increments()`` gives the encoder-derived odometry increments
    for :attr:`odometry` (an :class:`~mobrob_gym.world.kinematics.OdometryModel`).
    """

    kind: str = ""

    def __init__(
        self,
        spec: VehicleSpec,
        params: object,
        wheels: list[Wheel],
        odometry: OdometryModel,
        mass: float,
        cog_x: float,
        drive: DriveParams,
    ) -> None:
        self.spec = spec
        self.params = params
        self.odometry = odometry
        self.wheels = wheels
        self.mass = mass
        self.cog_x = cog_x
        self._drive = drive
        length, width, off = spec.footprint_length, spec.footprint_width, spec.footprint_offset
        moment = mass * (length**2 + width**2) / 12.0 + mass * (off - cog_x) ** 2
        # The pymunk body's origin is the centre of gravity (an exact pickle round-trip needs
        # center_of_gravity = 0); the reference-point pose is derived from it.
        self.body = pymunk.Body(mass, moment)
        hl, hw = 0.5 * length, 0.5 * width
        ox = off - cog_x
        verts = [(ox - hl, -hw), (ox + hl, -hw), (ox + hl, hw), (ox - hl, hw)]
        self.shape = pymunk.Poly(self.body, verts)
        self.shape.collision_type = COLLISION_ROBOT
        self._inv_mass = 1.0 / mass
        self._inv_moment = 1.0 / moment
        loads = _static_loads([(w.x, w.y) for w in wheels], cog_x, mass)
        for w, n in zip(wheels, loads, strict=True):
            w.load = n
            w.rx = w.x - cog_x
            w.ry = w.y
            w.inv_m = self._inv_mass
            w.inv_i = self._inv_moment
            w.set_angle(w.angle)
        self._driven = [w for w in wheels if w.driven]
        self._passive = [w for w in wheels if w.kind == "passive"]
        # The wheels' contact state in one table (contact.py): driven rows, passive, the rest.
        order = self._driven + self._passive + [w for w in wheels if w.kind == "caster"]
        self._wheel_state = np.zeros((len(order), N_STATE))
        for row, w in enumerate(order):
            w.attach(self._wheel_state, row)
        self._wheel_rows = np.array([order.index(w) for w in wheels], dtype=np.int64)
        self._contact_counts = (len(self._driven), len(self._passive))
        self._mu_rows = np.zeros(len(order))  # run_substeps' friction per row (scratch)
        self._max_accel = drive.max_wheel_accel
        # Steering servo (rate 0: none, as for differential drive).
        self._steer_rate = spec.max_steer_rate
        self.steering_angle = 0.0  # [rad] actual (= measured) servo angle
        self.steer_target = 0.0  # [rad]
        self._steer_sum = 0.0
        self._steer_count = 0
        self.v_command = 0.0  # [m/s]
        self.turn_command = 0.0  # [rad/s] or [rad]
        self._elapsed = 0.0  # [s] since the last control update

    # ------------------------------------------------------------------ commands
    def command_from_action(self, action: Sequence[float] | np.ndarray) -> tuple[float, float]:
        """Map an action in [-1, 1]^2 (checked and clipped by :func:`clip_action`) to ``(v
        [m/s], turn)``."""
        a0, a1 = clip_action(action)
        return a0 * self.spec.max_speed, a1 * self.spec.max_turn

    def apply_action(self, a0: float, a1: float) -> None:
        """``set_command(*command_from_action((a0, a1)))`` for an action that
        :func:`clip_action` has checked (the env's hot path: no second check)."""
        self.v_command = a0 * self.spec.max_speed
        self.turn_command = a1 * self.spec.max_turn
        if self._steer_rate > 0.0:
            self.steer_target = self.turn_command

    def set_command(self, v: float, turn: float) -> None:
        """Command forward speed ``v`` [m/s] and ``turn`` (yaw rate [rad/s] for differential,
        steering angle [rad] otherwise); both are clamped to the spec's limits."""
        v = float(v)
        turn = float(turn)
        if not (math.isfinite(v) and math.isfinite(turn)):
            raise ValueError(f"command must be finite, got v={v!r}, turn={turn!r}")
        vm = self.spec.max_speed
        tm = self.spec.max_turn
        self.v_command = -vm if v < -vm else (vm if v > vm else v)
        self.turn_command = -tm if turn < -tm else (tm if turn > tm else turn)
        if self._steer_rate > 0.0:
            self.steer_target = self.turn_command

    def _wheel_targets(self) -> list[float]:
        """Speed-loop targets [rad/s] for the driven wheels (subclass: the kinematics)."""
        raise NotImplementedError

    def _set_wheel_angles(self) -> None:
        """Turn the steered wheels to match ``steering_angle`` (subclass hook)."""

    # ------------------------------------------------------------------ loops
    def control_update(self, dt: float) -> None:
        """Run the wheel-speed loops for the next control interval of ``dt`` [s].

        The encoder speed is the tick difference over the interval just elapsed.
        """
        elapsed = self._elapsed if self._elapsed > 0.0 else dt
        self._elapsed = 0.0
        a = self._max_accel
        for wheel, target in zip(self._driven, self._wheel_targets(), strict=True):
            wheel.speed_loop(target, elapsed, a)

    def apply_forces(self, dt: float, mu: float | Sequence[float]) -> None:
        """One physics substep of ``dt`` [s]: steering servo, motors, wheel-floor contact.

        ``mu`` [-] is the floor friction: a float, or one value per wheel (order of
        ``wheels``). Sets the body's force and torque; the world then steps pymunk by ``dt``.
        The hot path: the contact runs compiled on the wheel-state table
        (:func:`~mobrob_gym.world.contact.contact_substep`), the body is read and written by
        direct chipmunk calls.
        """
        self._elapsed += dt
        if self._steer_rate > 0.0:
            self._steer_substep(dt)
        if mu.__class__ is float:
            mu_rows = _NO_MU
        elif np.ndim(mu) == 0:  # an int or a numpy scalar
            mu, mu_rows = float(mu), _NO_MU
        else:  # one value per wheel, in the order of ``wheels``: to the table's rows
            per_wheel = np.asarray(mu, dtype=np.float64).reshape(-1)
            if per_wheel.shape != self._wheel_rows.shape:
                raise ValueError(
                    f"mu must be one float or one per wheel ({len(self.wheels)}), got {mu!r}"
                )
            mu_rows = np.empty(per_wheel.shape[0])
            mu_rows[self._wheel_rows] = per_wheel
            mu = 0.0
        ptr = _handle(self.body)
        vel = _get_vel(ptr)
        fx, fy, torque = contact_substep(
            self._wheel_state, *self._contact_counts, dt, mu, mu_rows, _get_angle(ptr),
            _get_ang_vel(ptr), vel.x, vel.y, self._inv_mass, self._inv_moment, self.mass,
        )  # fmt: skip
        _set_force(ptr, (fx, fy))
        _set_torque(ptr, torque)

    def run_substeps(self, space: pymunk.Space, ground: Ground, n: int, dt: float) -> None:
        """``n`` physics substeps of ``dt`` [s] in ``space`` on the floor ``ground``: each is
        :meth:`apply_forces` at the friction under each wheel (``ground.mu_under`` at the
        body's pose), then ``space.step(dt)``.

        The world's hot loop: the floor look-up and the contact are one compiled call a
        substep (:func:`~mobrob_gym.world.contact.contact_on_floor`), with the arithmetic of
        the two calls it replaces, so the episodes are the same bit for bit
        (``tests/world/test_contact.py``); a floor without patches takes the plain
        :func:`~mobrob_gym.world.contact.contact_substep` with its one friction."""
        st = self._wheel_state
        n_driven, n_passive = self._contact_counts
        table = ground.patch_table
        base = float(ground.mu)
        mu_rows = self._mu_rows
        inv_m, inv_i, mass = self._inv_mass, self._inv_moment, self.mass
        steered = self._steer_rate > 0.0
        ptr = _handle(self.body)
        patched = table.shape[0] > 0
        for _ in range(n):
            self._elapsed += dt
            if steered:
                self._steer_substep(dt)
            vel = _get_vel(ptr)
            if patched:
                pos = _get_pos(ptr)
                fx, fy, torque = contact_on_floor(
                    st, n_driven, n_passive, dt, table, base, mu_rows, pos.x, pos.y,
                    _get_angle(ptr), _get_ang_vel(ptr), vel.x, vel.y, inv_m, inv_i, mass,
                )  # fmt: skip
            else:  # one friction for every wheel: the plain substep
                fx, fy, torque = contact_substep(
                    st, n_driven, n_passive, dt, base, _NO_MU, _get_angle(ptr),
                    _get_ang_vel(ptr), vel.x, vel.y, inv_m, inv_i, mass,
                )  # fmt: skip
            _set_force(ptr, (fx, fy))
            _set_torque(ptr, torque)
            space.step(dt)

    def _steer_substep(self, dt: float) -> None:
        """Rate-limited steering servo: move toward the target by at most rate * dt."""
        cur = self.steering_angle
        err = self.steer_target - cur
        if err != 0.0:
            step = self._steer_rate * dt
            cur = self.steer_target if abs(err) <= step else cur + math.copysign(step, err)
            self.steering_angle = cur
            self._set_wheel_angles()
        self._steer_sum += cur
        self._steer_count += 1

    # ------------------------------------------------------------------ sensing
    def read_increments(self) -> np.ndarray:
        """Odometry increments (k,) since the last call (order: ``odometry.increment_names``)."""
        raise NotImplementedError

    def _mean_steer(self) -> float:
        """Mean measured steering angle [rad] over the substeps since the last read."""
        n = self._steer_count
        mean = self._steer_sum / n if n else self.steering_angle
        self._steer_sum = 0.0
        self._steer_count = 0
        return mean

    @property
    def pose(self) -> np.ndarray:
        """True pose (x [m], y [m], theta [rad]) of the reference point."""
        ptr = _handle(self.body)
        pos = _get_pos(ptr)
        a = _get_angle(ptr)
        cx = self.cog_x
        return np.array([pos.x - math.cos(a) * cx, pos.y - math.sin(a) * cx, wrap_angle(a)])

    def place(self, x: float, y: float, theta: float) -> None:
        """Put the reference point at (x, y) [m] with heading theta [rad] (body only)."""
        cx = self.cog_x
        self.body.angle = theta
        self.body.position = (x + math.cos(theta) * cx, y + math.sin(theta) * cx)

    @property
    def speed(self) -> float:
        """True forward speed [m/s] of the reference point (body frame, signed)."""
        vx, vy = self.body.velocity
        a = self.body.angle
        return math.cos(a) * vx + math.sin(a) * vy

    @property
    def yaw_rate(self) -> float:
        """True yaw rate [rad/s]."""
        return self.body.angular_velocity

    def wheel_positions(self) -> list[tuple[float, float]]:
        """World positions (x, y) [m] of every wheel's contact point (order of ``wheels``)."""
        x0, y0 = self.body.position
        a = self.body.angle
        c = math.cos(a)
        s = math.sin(a)
        return [(x0 + c * w.rx - s * w.ry, y0 + s * w.rx + c * w.ry) for w in self.wheels]

    def wheel_states(self) -> np.ndarray:
        """(W, 3) world ``[x, y, heading]`` of each wheel, for rendering (casters trail)."""
        a = self.body.angle
        out = np.empty((len(self.wheels), 3))
        out[:, :2] = self.wheel_positions()
        for i, w in enumerate(self.wheels):
            if w.kind == "caster":
                vx, vy = self.body.velocity_at_local_point((w.rx, w.ry))
                if vx * vx + vy * vy > 1e-6:
                    w.set_angle(math.atan2(vy, vx) - a)
            out[i, 2] = w.angle + a
        out[:, 2] = wrap_angle(out[:, 2])
        return out

    # ------------------------------------------------------------------ state
    def reset_state(self) -> None:
        """Zero wheels, encoders, speed loops, steering and commands (not the body pose)."""
        for w in self.wheels:
            w.reset()
        self.steering_angle = 0.0
        self.steer_target = 0.0
        self._steer_sum = 0.0
        self._steer_count = 0
        self._set_wheel_angles()
        self.v_command = 0.0
        self.turn_command = 0.0
        self._elapsed = 0.0

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r})"

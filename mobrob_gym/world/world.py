"""The physics world: a pymunk space with walls, one vehicle, and the floor's friction field.

``World(walls, vehicle, config, ground, start_pose)``; per control step
``world.step_control(n_substeps)`` runs the vehicle's wheel-speed loops once and then
``n_substeps`` fixed-``dt`` substeps, each re-applying the wheel forces (pymunk clears them)
with the floor friction at every wheel. Robot-wall contacts are caught with pymunk 7's
``space.on_collision`` and reported as ``world.collided`` (any contact during the last control
step) and ``world.collision_count`` (contacts begun since reset).

Deterministic (same inputs, bit-identical trajectory) and picklable: the collision callbacks
are module-level functions and their data a small plain object.

A realistic world (all off by default, which is the v0 world exactly) also holds unmapped
clutter (``clutter=``, a :class:`~mobrob_gym.world.clutter.Clutter`: boxes as static segments,
cylinders as static circles, both colliding like walls) and people (``people=``, a
:class:`~mobrob_gym.world.people.People`: kinematic discs moved once per control step before
the substeps). Robot-person contacts are counted apart from the wall ones:
``world.collided_person`` and ``world.person_collision_count``. ``world.obstacle_circles``
``(C, 3)`` ``[x, y, r]`` holds the cylinders and the people's current discs (updated in place
after every control step) for the scanner's circle caster
(:mod:`mobrob_gym.sensors.raycast_world`).

Memory: pymunk 7 keeps a space's collision handler alive through a self-referencing cffi
handle, which leaks the C side of every discarded space (about 10-20 KB per world with a
corridor map: 50 KB per episode, hundreds of MB over a long training run).
:meth:`World.close` breaks that reference (the env calls it on the old world at every reset
and on ``env.close()``); a closed world no longer reports collisions. (Clearing it from a
``weakref.finalize`` callback was measured not to help: it must happen while the world lives.)
Every shape and body holds such a handle to itself as well, so a dropped world was garbage for
the cyclic collector, freed only at Python's rare full collections: ``close`` drops those handles
too, so the world is freed by reference counting when the env lets it go, and it keeps an empty
space (stepping it moves nothing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from mobrob_gym.config import (
    check_finite,
    check_in_range,
    check_int,
    check_nonneg,
    check_positive,
)
from mobrob_gym.world.clutter import Clutter
from mobrob_gym.world.ground import Ground
from mobrob_gym.world.people import COLLISION_PERSON, People
from mobrob_gym.world.vehicle_base import COLLISION_ROBOT, Vehicle

__all__ = ["COLLISION_PERSON", "COLLISION_WALL", "PhysicsConfig", "World"]

COLLISION_WALL = 2  # pymunk collision_type of wall segments

try:  # Direct chipmunk setters skip pymunk's attribute layer (a hundred shapes per reset).
    from pymunk._chipmunk_cffi import lib as _cp

    def _set_surface(shape: pymunk.Shape, friction: float, elasticity: float) -> None:
        """``shape.friction, shape.elasticity, shape.collision_type = friction, elasticity,
        COLLISION_WALL``, through chipmunk."""
        ptr = shape._shape
        _cp.cpShapeSetFriction(ptr, friction)
        _cp.cpShapeSetElasticity(ptr, elasticity)
        _cp.cpShapeSetCollisionType(ptr, COLLISION_WALL)

except (ImportError, AttributeError):  # pragma: no cover - a pymunk without the cffi layout

    def _set_surface(shape: pymunk.Shape, friction: float, elasticity: float) -> None:
        shape.friction = friction
        shape.elasticity = elasticity
        shape.collision_type = COLLISION_WALL


def _static_segments(
    static: pymunk.Body, segments: np.ndarray, radius: float, friction: float, elasticity: float
) -> list[pymunk.Shape]:
    """Wall-like static segment shapes ``(S, 4)`` [m] of ``radius`` [m] on ``static``."""
    shapes = []
    for x1, y1, x2, y2 in segments.tolist():
        seg = pymunk.Segment(static, (x1, y1), (x2, y2), radius)
        _set_surface(seg, friction, elasticity)
        shapes.append(seg)
    return shapes


@dataclass(frozen=True)
class PhysicsConfig:
    """Physics settings.

    Attributes:
        dt: fixed physics substep [s].
        wall_radius: thickness radius of the wall segments [m].
        wall_friction: Coulomb friction robot body / wall [-] (pymunk combines by product
            with ``robot_friction``).
        robot_friction: friction of the robot's body shape [-].
        wall_elasticity: restitution of robot-wall impacts [-] (0: no bounce).
        solver_iterations: pymunk's contact solver iterations [-].
        mu: base floor friction [-]: the ground a World gets when built without one (the env
            builds its :class:`~mobrob_gym.world.ground.Ground` from it plus patches).
    """

    dt: float = 0.01  # [s]
    wall_radius: float = 0.02  # [m]
    wall_friction: float = 0.5  # [-]
    robot_friction: float = 0.5  # [-]
    wall_elasticity: float = 0.0  # [-]
    solver_iterations: int = 10  # [-]
    mu: float = 0.8  # [-]

    def __post_init__(self) -> None:
        check_positive("dt", self.dt, "s")
        if self.dt > 0.05:
            raise ValueError(f"dt must be <= 0.05 [s] for stable wheel contact, got {self.dt!r}")
        check_nonneg("wall_radius", self.wall_radius, "m")
        check_nonneg("wall_friction", self.wall_friction, "-")
        check_nonneg("robot_friction", self.robot_friction, "-")
        check_in_range("wall_elasticity", self.wall_elasticity, 0.0, 1.0, "-")
        check_int("solver_iterations", self.solver_iterations, 1)
        check_nonneg("mu", self.mu, "-")


class _ContactLog:
    """Collision bookkeeping shared with the pymunk callbacks (picklable)."""

    __slots__ = ("count", "touching")

    def __init__(self) -> None:
        self.touching = False
        self.count = 0

    def __getstate__(self):
        return (self.touching, self.count)

    def __setstate__(self, state) -> None:
        self.touching, self.count = state


def _on_begin(arbiter: pymunk.Arbiter, space: pymunk.Space, log: _ContactLog) -> None:
    log.touching = True
    log.count += 1


def _on_touch(arbiter: pymunk.Arbiter, space: pymunk.Space, log: _ContactLog) -> None:
    log.touching = True


_SELF_HANDLES = ("_h", "_data_handle", "_userData")  # pymunk 7: Shape, Body, CollisionHandler


def _release_space(space: pymunk.Space) -> None:
    """Break pymunk's self-references so that the space, its bodies and shapes are freed by
    reference counting as soon as the world is dropped, not by the cyclic collector later.

    pymunk 7 gives every shape, body and collision handler a cffi handle to itself (its C user
    data): a reference cycle each, so a dropped world is garbage that only a full collection
    frees, which Python runs rarely in a process with many long-lived objects; the piles of
    chipmunk memory freed late fragment the heap (issue 17, item 12: a vector env's workers grew
    10-20 KB per episode). The space must not step afterwards (it is emptied of its handlers,
    and the C side's user data would dangle; :meth:`World.close` swaps in an empty space)."""
    handlers = getattr(space, "_handlers", None)
    if isinstance(handlers, dict):
        for h in handlers.values():
            h.begin = h.pre_solve = None
            h.__dict__.pop("_userData", None)
        handlers.clear()
    for obj in (*space.shapes, *space.bodies, space.static_body):
        for name in _SELF_HANDLES:
            obj.__dict__.pop(name, None)


def _as_walls(walls: object) -> np.ndarray:
    """(W, 4) float array from an array-like or an object with a ``walls`` attribute."""
    walls = getattr(walls, "walls", walls)
    arr = np.asarray(walls if walls is not None else np.zeros((0, 4)), dtype=float)
    if arr.size == 0:
        return np.zeros((0, 4))
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"walls must be a (W, 4) array [x1, y1, x2, y2] [m], got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("walls must be finite [m]; found NaN or inf")
    return arr


class World:
    """pymunk space (no gravity), static walls, one vehicle, a ground friction field.

    Args:
        walls: (W, 4) segments ``[x1, y1, x2, y2]`` [m], or a map object with ``.walls``.
        vehicle: from :func:`~mobrob_gym.world.make_vehicle` (owned by this world afterwards).
        config: :class:`PhysicsConfig` (default: defaults).
        ground: :class:`~mobrob_gym.world.ground.Ground` (default: uniform ``config.mu``).
        start_pose: (x [m], y [m], theta [rad]).
        clutter: unmapped static clutter (default: none).
        people: pedestrians (default: none); owned by this world afterwards.
    """

    def __init__(
        self,
        walls: object,
        vehicle: Vehicle,
        config: PhysicsConfig | None = None,
        ground: Ground | None = None,
        start_pose: tuple[float, float, float] | np.ndarray = (0.0, 0.0, 0.0),
        *,
        clutter: Clutter | None = None,
        people: People | None = None,
    ) -> None:
        self.config = config if config is not None else PhysicsConfig()
        self.ground = ground if ground is not None else Ground(mu=self.config.mu)
        self.vehicle = vehicle
        self.walls = _as_walls(walls)
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = self.config.solver_iterations
        self.space = space
        c = self.config
        seg_shapes = _static_segments(space.static_body, self.walls, c.wall_radius,
                                      c.wall_friction, c.wall_elasticity)  # fmt: skip
        vehicle.shape.friction = self.config.robot_friction
        vehicle.shape.elasticity = self.config.wall_elasticity
        space.add(vehicle.body, vehicle.shape, *seg_shapes)
        self._log = _ContactLog()
        space.on_collision(
            COLLISION_ROBOT,
            COLLISION_WALL,
            begin=_on_begin,
            pre_solve=_on_touch,
            data=self._log,
        )
        self.clutter = clutter if clutter is not None and len(clutter) else None
        self.people = people if people is not None and len(people) else None
        self._person_log = _ContactLog()
        self.obstacle_circles = np.zeros((0, 3))
        if self.clutter is not None or self.people is not None:
            self._add_realism()
        self.time = 0.0  # [s]
        self.collided = False
        self.reset(start_pose)

    def close(self) -> None:
        """Release pymunk's collision handler so that the space can be freed (see the module
        docstring). Call it when the world is no longer needed; idempotent. The closed world
        keeps an empty space: stepping it moves nothing."""
        _release_space(self.space)
        self.space = pymunk.Space()

    def _add_realism(self) -> None:
        """Clutter (static, like walls) and people (kinematic) into the space."""
        cfg = self.config
        space = self.space
        shapes: list[pymunk.Shape] = []
        n_static = 0
        if self.clutter is not None:
            static = space.static_body
            shapes = _static_segments(static, self.clutter.segments(), cfg.wall_radius,
                                      cfg.wall_friction, cfg.wall_elasticity)  # fmt: skip
            for x, y, r in self.clutter.circles.tolist():
                circle = pymunk.Circle(static, r, (x, y))
                _set_surface(circle, cfg.wall_friction, cfg.wall_elasticity)
                shapes.append(circle)
            n_static = self.clutter.circles.shape[0]
        if shapes:
            space.add(*shapes)
        n_people = 0
        if self.people is not None:
            self.people.add_to_space(space)
            n_people = len(self.people)
            space.on_collision(
                COLLISION_ROBOT,
                COLLISION_PERSON,
                begin=_on_begin,
                pre_solve=_on_touch,
                data=self._person_log,
            )
        self.obstacle_circles = np.zeros((n_static + n_people, 3))
        if n_static:
            self.obstacle_circles[:n_static] = self.clutter.circles
        self._n_static_circles = n_static
        self._sync_circles()

    def _sync_circles(self) -> None:
        """The people's discs into ``obstacle_circles`` (in place)."""
        if self.people is not None:
            k = self._n_static_circles
            self.obstacle_circles[k:, :2] = self.people.positions
            self.obstacle_circles[k:, 2] = self.people.radii

    @property
    def collision_count(self) -> int:
        """Robot-wall contacts (clutter included) begun since the last :meth:`reset`."""
        return self._log.count

    @property
    def person_collision_count(self) -> int:
        """Robot-person contacts begun since the last :meth:`reset`."""
        return self._person_log.count

    def _place(self, pose) -> None:
        x, y, theta = (check_finite(n, float(v), u) for n, v, u in
                       zip(("x", "y", "theta"), pose, ("m", "m", "rad"), strict=True))  # fmt: skip
        self.vehicle.place(x, y, theta)
        self.space.reindex_shapes_for_body(self.vehicle.body)

    def reset(self, pose=(0.0, 0.0, 0.0)) -> None:
        """Place the vehicle at rest at ``pose``; zero wheels, encoders, time and collisions."""
        self._place(pose)
        body = self.vehicle.body
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        body.force = (0.0, 0.0)
        body.torque = 0.0
        self.vehicle.reset_state()
        self.time = 0.0
        self.collided = False
        self._log.touching = False
        self._log.count = 0
        self.collided_person = False
        self._person_log.touching = False
        self._person_log.count = 0
        if self.people is not None:
            self.people.reset()
            self._sync_circles()

    def teleport(self, pose) -> None:
        """Move the vehicle to ``pose`` (kidnapping): velocities keep their body-frame values,
        wheel spins and encoder counts are kept (odometry sees no jump)."""
        body = self.vehicle.body
        d_theta = float(pose[2]) - body.angle
        vx, vy = body.velocity
        c = math.cos(d_theta)
        s = math.sin(d_theta)
        self._place(pose)
        body.velocity = (c * vx - s * vy, s * vx + c * vy)

    def substep(self) -> None:
        """One physics substep: wheel forces at the floor friction under each wheel, then
        pymunk."""
        self.vehicle.run_substeps(self.space, self.ground, 1, self.config.dt)

    def body_centre(self) -> np.ndarray:
        """``(x, y)`` [m] of the centre of the robot's footprint rectangle: what people keep
        clear of and yield to (``world.people.keep_clear``, ``yield_distance``: distances from
        the robot's body, not from its reference point, which lies at the rear axle of a
        front-steered vehicle, 0.15 m behind its centre and 0.38 m behind its nose)."""
        x, y, theta = self.vehicle.pose
        off = self.vehicle.spec.footprint_offset
        return np.array([x + off * math.cos(theta), y + off * math.sin(theta)])

    def step_control(self, n_substeps: int = 5) -> None:
        """One control step: the vehicle's wheel-speed loops, then ``n_substeps`` substeps.

        ``collided`` afterwards tells whether the robot touched a wall during this step,
        ``collided_person`` whether it touched a person.
        """
        dt = self.config.dt
        log = self._log
        log.touching = False
        people = self.people
        if people is not None:
            self._person_log.touching = False
            people.step(n_substeps * dt, self.body_centre())
        self.vehicle.control_update(n_substeps * dt)
        self.vehicle.run_substeps(self.space, self.ground, n_substeps, dt)
        self.time += n_substeps * dt
        self.collided = log.touching
        if people is not None:
            self.collided_person = self._person_log.touching
            self._sync_circles()

"""People who walk about the world: kinematic pymunk discs that block beams and can be hit.

``People(cfg, free_map, centre, closed, rng, start_xy)`` places ``cfg.count`` pedestrians; the
world adds them to its space (:meth:`People.add_to_space`) and, once per control step, calls
:meth:`People.step` with the control period and the robot's position (the world hands in the
centre of the robot's footprint, :meth:`~mobrob_gym.world.world.World.body_centre`), which
moves every person and hands pymunk each body's velocity for the substeps. Each person is a
disc of ``radius`` [m] on a kinematic body (infinite mass: a person pushes the robot aside, is
not pushed, and passes through walls in pymunk, so the walking rules below keep people in the
free space).

Two kinds of walker (``beside_fraction`` of them walk beside the path, the rest wander):

- **Beside the path.** A person keeps a lane at ``lane`` [m] (drawn from ``lane_offset``) to
  one side of the centre line and walks along it (either direction; an open path's end turns
  them round, or with ``goal_clearance`` the lane's end that far before it). Where a wall or
  clutter blocks the lane, the person steps in towards the path, never closer than
  ``min_offset`` [m] (the lane's profile along the path, worked out once: the largest offset
  up to the lane with free space all the way in from the centre line, changing by at most
  1 m sideways per metre along; it may come below ``min_offset`` where clutter stands beside
  a narrow corridor).
  Now and then (rate ``cross_rate`` [1/s]) the person **crosses** to the other side, walking
  at ``cross_angle`` [rad] to the path; on the centre line they pause with probability
  ``dwell_prob`` for up to ``dwell_max`` [s] (bounded: nobody stands on the path for long).
  A person does not start a crossing, nor pause on the path, while the robot is within
  ``yield_distance`` [m] (people let a moving machine pass).
- **Keeping clear of the robot** (both kinds): a step that would end within ``keep_clear``
  [m] of the robot's position (its body's centre), and closer than before, is not taken: the
  person stands for that step, then a beside-walker turns round and gives up a crossing (back
  to its side), a wanderer picks another waypoint, one that leads away from the robot, after
  a 0.5 s pause (within ``aside_range`` if set: a step aside; finding none, it stands 0.5 s
  and looks again). So people do not walk into the robot, and a robot waiting for a person
  is not waited for in turn (no mutual standstill); the robot can still drive into a person,
  which is the controller's failure.
- **Wandering.** A person walks in a straight line to a waypoint in the free space (within
  ``wander_range`` [m] along each axis, at least ``min_offset`` from the centre line and
  ``goal_clearance`` from an open path's end, in line of sight: the straight walk stays
  ``radius`` clear of walls and clutter), pauses there for up to ``pause_max`` [s] and picks
  the next (none found: pauses 0.5 s and tries again). Their walks may cross the path; they
  do not pause on it.
- **The goal kept clear** (``goal_clearance`` > 0, open paths; off by default and in every
  preset): the corridor map closes the corridor just behind the path's end, so people who
  wander or walk into that dead end can be cornered there by the arriving robot (they keep
  clear of it, and it waits for them). With the option no wanderer goes there and the lanes
  end before it; measured, a beside-walker the robot traps at the shortened lane's end stands
  there just the same (``docs/baselines_results.md``), which is why it is off.

Walking speeds are drawn per person from ``N(speed_mean, speed_std^2)`` clipped to
``speed_range``. People do not avoid each other (no crowd model; discs may overlap).

Every random draw comes from the Generator handed in (kept by the object, so a pickled world
goes on drawing the same numbers); each step draws a fixed ``(N, 3)`` block of uniforms, plus
the candidates of a new waypoint whenever a wanderer arrives. Placement: one person after the
other, by rejection (batches of 32 candidates, at most 40 batches each), at least ``2 radius +
gap`` from the others and ``start_clearance`` [m] from the robot's start; more people than the
free space holds raise ``ValueError`` naming ``world.people.count``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from mobrob_gym.config import check_in_range, check_nonneg, check_positive
from mobrob_gym.world.map_geometry import point_segment_distance
from mobrob_gym.world.map_model import Map, sample_free_points
from mobrob_gym.world.people_kernels import free_runs, walk_step
from mobrob_gym.world.placement_kernels import FreeTest

__all__ = ["COLLISION_PERSON", "People", "PeopleConfig"]

try:  # direct chipmunk calls, as the vehicle does: cheaper than pymunk's Body properties
    from pymunk._chipmunk_cffi import lib as _cp

    _set_position = _cp.cpBodySetPosition
    _set_velocity = _cp.cpBodySetVelocity

    def _handle(body: pymunk.Body):
        return body._body

except (ImportError, AttributeError):  # pragma: no cover - a pymunk without the cffi layout

    def _handle(body: pymunk.Body):
        return body

    def _set_position(b, p):
        b.position = p

    def _set_velocity(b, v):
        b.velocity = v


COLLISION_PERSON = 3  # pymunk collision_type of a person's disc
BESIDE, WANDER = 0, 1  # walking modes [-]
_BATCH, _BATCHES = 32, 40  # placement candidates per draw, draws per person [-]
_OFFSET_STEP = 0.05  # lateral resolution of a lane's profile [m]
_PROFILE_DS = 0.1  # arc-length resolution of a lane's profile [m]
_SIGHT_STEP = 0.1  # spacing of the line-of-sight test points [m]


@dataclass(frozen=True)
class PeopleConfig:
    """Pedestrians (default: none, as in v0). See the module docstring for the behaviours.

    Attributes:
        count: number of people [-].
        radius: radius of a person's disc [m].
        speed_mean, speed_std: walking speed distribution [m/s].
        speed_range: walking speeds are clipped to this (lo, hi) [m/s].
        beside_fraction: share of people who walk beside the path (the rest wander) [-].
        lane_offset: range of a beside-walker's lane offset from the centre line [m].
        min_offset: closest a walker's centre comes to the centre line but when crossing [m].
        cross_rate: rate at which a beside-walker starts a crossing [1/s].
        cross_angle: angle between a crossing walker's direction and the path [rad].
        dwell_prob: chance that a crossing walker pauses on the centre line [-].
        dwell_max: longest such pause [s] (uniform in [0, dwell_max]).
        pause_max: longest pause of a wanderer at a waypoint [s] (uniform in [0, pause_max]).
        wander_range: a wanderer's next waypoint is at most this far along each axis [m].
        yield_distance: no crossing starts and no pause on the path with the robot this close [m].
        start_clearance: least distance from the robot's start to a person at placement [m].
        goal_clearance: people keep this far from an open path's end, the robot's goal [m]:
            no wanderer's waypoint or start there, and the lanes end this far before it
            (beside-walkers turn round there); 0: they may stand at the goal.
        aside_range: a wanderer kept off the robot looks for its next waypoint (one away from
            the robot) within this range along each axis [m], a step aside; 0: within
            ``wander_range``, as any waypoint.
        keep_clear: people do not step closer to the robot than this [m] (0: they walk on).
        gap: least gap between two people at placement [m].
    """

    count: int = 0  # [-]
    radius: float = 0.2  # [m]
    speed_mean: float = 1.34  # [m/s]
    speed_std: float = 0.26  # [m/s]
    speed_range: tuple[float, float] = (0.5, 2.0)  # [m/s]
    beside_fraction: float = 0.5  # [-]
    lane_offset: tuple[float, float] = (0.75, 1.5)  # [m]
    min_offset: float = 0.45  # [m]
    cross_rate: float = 1.0 / 30.0  # [1/s]
    cross_angle: float = math.pi / 3.0  # [rad]
    dwell_prob: float = 0.1  # [-]
    dwell_max: float = 3.0  # [s]
    pause_max: float = 4.0  # [s]
    wander_range: float = 4.0  # [m]
    yield_distance: float = 2.0  # [m]
    start_clearance: float = 1.5  # [m]
    goal_clearance: float = 0.0  # [m]
    aside_range: float = 0.0  # [m]
    keep_clear: float = 0.0  # [m]
    gap: float = 0.1  # [m]

    def __post_init__(self) -> None:
        k = "world.people."
        if isinstance(self.count, bool) or not isinstance(self.count, int | np.integer):
            raise ValueError(f"{k}count must be an integer >= 0 [-], got {self.count!r}")
        if self.count < 0:
            raise ValueError(f"{k}count must be >= 0 [-], got {self.count}")
        check_positive(k + "radius", self.radius, "m")
        check_positive(k + "speed_mean", self.speed_mean, "m/s")
        check_nonneg(k + "speed_std", self.speed_std, "m/s")
        for name, unit in (("speed_range", "m/s"), ("lane_offset", "m")):
            v = getattr(self, name)
            if not hasattr(v, "__len__") or len(v) != 2:
                raise ValueError(f"{k}{name} must be a (lo, hi) pair [{unit}], got {v!r}")
            lo = check_positive(f"{k}{name}[0]", v[0], unit)
            if check_positive(f"{k}{name}[1]", v[1], unit) < lo:
                raise ValueError(f"{k}{name} must have lo <= hi [{unit}], got {tuple(v)!r}")
        check_in_range(k + "beside_fraction", self.beside_fraction, 0.0, 1.0)
        check_nonneg(k + "min_offset", self.min_offset, "m")
        if self.min_offset > self.lane_offset[0]:
            raise ValueError(
                f"{k}min_offset must be <= lane_offset[0] [m], got {self.min_offset!r} > "
                f"{self.lane_offset[0]!r}"
            )
        check_nonneg(k + "cross_rate", self.cross_rate, "1/s")
        check_in_range(k + "cross_angle", self.cross_angle, 0.05, math.pi / 2, "rad")
        check_in_range(k + "dwell_prob", self.dwell_prob, 0.0, 1.0)
        check_nonneg(k + "dwell_max", self.dwell_max, "s")
        check_nonneg(k + "pause_max", self.pause_max, "s")
        check_positive(k + "wander_range", self.wander_range, "m")
        check_nonneg(k + "yield_distance", self.yield_distance, "m")
        check_nonneg(k + "start_clearance", self.start_clearance, "m")
        check_nonneg(k + "goal_clearance", self.goal_clearance, "m")
        check_nonneg(k + "aside_range", self.aside_range, "m")
        check_nonneg(k + "keep_clear", self.keep_clear, "m")
        check_nonneg(k + "gap", self.gap, "m")


def _vertex_normals(pts: np.ndarray, closed: bool) -> np.ndarray:
    """Unit left normals ``(M, 2)`` at the vertices of a polyline (central differences)."""
    if closed:  # pts[-1] == pts[0]
        prev = np.vstack((pts[-2:-1], pts[:-1]))
        nxt = np.vstack((pts[1:], pts[1:2]))
    else:
        prev = np.vstack((pts[:1], pts[:-1]))
        nxt = np.vstack((pts[1:], pts[-1:]))
    t = nxt - prev
    t /= np.maximum(np.hypot(t[:, 0], t[:, 1]), 1e-12)[:, None]
    return np.column_stack((-t[:, 1], t[:, 0]))


def _slope_limited(p: np.ndarray, s: np.ndarray, slope: float, closed: bool) -> np.ndarray:
    """The largest ``q <= p`` with ``|dq/ds| <= slope`` (erosion by a cone; wraps if closed)."""
    if closed:
        period = s[-1] + (s[1] - s[0])
        q = _slope_limited(
            np.concatenate((p, p, p)), np.concatenate((s, s + period, s + 2 * period)), slope, False
        )
        return q[p.size : 2 * p.size]
    fwd = slope * s + np.minimum.accumulate(p - slope * s)
    bwd = -slope * s + np.minimum.accumulate((p + slope * s)[::-1])[::-1]
    return np.minimum(fwd, bwd)


class People:
    """Pedestrians of one world (see the module docstring).

    Args:
        cfg: :class:`PeopleConfig`.
        free_map: the world's geometry (walls and clutter, clutter as holes of the region):
            where people may stand.
        centre: the path's centre line ``(M, 2)`` [m], densely sampled; for a closed path the
            first point repeated at the end.
        closed: whether the path is closed.
        rng: the Generator every draw comes from (kept).
        start_xy: the robot's start [m] (people keep ``start_clearance`` from it).

    Plain arrays for a renderer: :attr:`positions` ``(N, 2)`` [m], :attr:`radii` ``(N,)`` [m],
    :attr:`velocities` ``(N, 2)`` [m/s] (of the last step), :attr:`modes` ``(N,)``
    (0 beside, 1 wander).
    """

    def __init__(
        self,
        cfg: PeopleConfig,
        free_map: Map,
        centre: np.ndarray,
        closed: bool,
        rng: np.random.Generator,
        start_xy: np.ndarray | tuple[float, float] = (np.inf, np.inf),
    ) -> None:
        self.config = cfg
        self.map = free_map
        self._free = FreeTest(free_map)  # free_map.is_free, compiled
        self.rng = rng
        pts = np.ascontiguousarray(centre, dtype=np.float64)
        self.closed = bool(closed)
        self._pts = pts
        self._segs = np.hstack((pts[:-1], pts[1:]))
        seg = np.diff(pts, axis=0)
        self._seg_len = np.maximum(np.hypot(seg[:, 0], seg[:, 1]), 1e-12)
        self._cum = np.concatenate(([0.0], np.cumsum(self._seg_len)))
        self.length = float(self._cum[-1])
        # the goal people keep clear of (None: no goal clearance), and where the lanes end
        self._goal = None if self.closed or cfg.goal_clearance <= 0.0 else pts[-1].copy()
        self.lane_end = self.length if self._goal is None else self.length - cfg.goal_clearance
        if self.lane_end <= 0.0:
            raise ValueError(
                f"world.people.goal_clearance = {cfg.goal_clearance} [m] leaves no lane on a "
                f"path of {self.length:.2f} m; lower world.people.goal_clearance"
            )
        self._nrm = _vertex_normals(pts, self.closed)
        n = cfg.count
        self.radii = np.full(n, cfg.radius)
        self.modes = np.where(rng.random(n) < cfg.beside_fraction, BESIDE, WANDER)
        self.speed = np.clip(rng.normal(cfg.speed_mean, cfg.speed_std, n), *cfg.speed_range)
        self.lane = rng.uniform(*cfg.lane_offset, n)
        self.dir = np.where(rng.random(n) < 0.5, 1.0, -1.0)
        self.side = np.where(rng.random(n) < 0.5, 1.0, -1.0)
        self._grid_s = np.arange(0.0, self.length, _PROFILE_DS)
        self._profile = self._lane_profiles()  # (N, 2, G): side -1 -> 0, +1 -> 1
        self.s = np.zeros(n)
        self.o = np.zeros(n)
        self.crossing = np.zeros(n, dtype=bool)
        self.dwell = np.zeros(n)
        self.goal = np.zeros((n, 2))
        self.positions = np.zeros((n, 2))
        self.velocities = np.zeros((n, 2))
        self._place(np.asarray(start_xy, dtype=np.float64).reshape(2))
        self.bodies: list[pymunk.Body] = []
        self._old = np.zeros((n, 2))
        self._arrived = np.zeros(n, dtype=np.int8)  # 1 at the goal, 2 blocked (walk_step)
        self._retry = np.zeros(n, dtype=bool)  # the last waypoint search found none [-]
        self._away = np.zeros(n, dtype=bool)  # ... and it was one away from the robot [-]
        self._cos_cross = math.cos(cfg.cross_angle)
        self._sin_cross = math.sin(cfg.cross_angle)
        self._initial = self._state()

    def __len__(self) -> int:
        return self.config.count

    # --- geometry ----------------------------------------------------------------------------

    def _frame(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centre-line points and unit left normals ``(K, 2)`` at arc lengths ``s`` [m]."""
        if self.closed:
            s = np.mod(s, self.length)
        k = np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, self._seg_len.size - 1)
        f = np.clip((s - self._cum[k]) / self._seg_len[k], 0.0, 1.0)[:, None]
        p = self._pts[k] + f * (self._pts[k + 1] - self._pts[k])
        nrm = (1.0 - f) * self._nrm[k] + f * self._nrm[k + 1]
        nrm /= np.maximum(np.hypot(nrm[:, 0], nrm[:, 1]), 1e-12)[:, None]
        return p, nrm

    def _point(self, s: np.ndarray, o: np.ndarray) -> np.ndarray:
        p, nrm = self._frame(s)
        return p + o[:, None] * nrm

    def _lane_profiles(self) -> np.ndarray:
        """Per person and side the lane offset along the path (see the module docstring)."""
        cfg = self.config
        n = cfg.count
        g = self._grid_s
        offs = _OFFSET_STEP * np.arange(math.floor(cfg.lane_offset[1] / _OFFSET_STEP + 1e-9) + 1)
        p, nrm = self._frame(g)
        out = np.empty((n, 2, g.size))
        if n == 0 or g.size == 0:
            return out
        clear = cfg.radius + _OFFSET_STEP / 2  # margin for the points between the samples
        # per person the offsets <= its lane; per grid point how many are free from the
        # inside out (compiled: each row stops at its first blocked offset)
        j_max = np.maximum(np.searchsorted(offs, self.lane + 1e-9), 1)
        runs = np.empty(g.size, dtype=np.int64)
        for si, side in enumerate((-1.0, 1.0)):
            if clear <= self._free.indexed_reach:
                free_runs(p, nrm, offs, side, int(j_max.max()), self._free.indexed_tables,
                          float(clear), runs)  # fmt: skip
            else:
                pts = p[:, None, :] + side * offs[None, :, None] * nrm[:, None, :]  # (G, J, 2)
                free = self._free(pts.reshape(-1, 2), clear).reshape(g.size, offs.size)
                runs = np.cumprod(free, axis=1).sum(axis=1)  # free from the inside out
            for i in range(n):
                count = np.minimum(runs, j_max[i])
                raw = _OFFSET_STEP * np.maximum(count - 1, 0)
                out[i, si] = np.maximum(_slope_limited(raw, g, 1.0, self.closed), 0.0)
        return out

    def _lane_at(self, idx: np.ndarray, side: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Signed lane offsets [m] of people ``idx`` on ``side`` (+-1) at arc lengths ``s``."""
        if self.closed:
            s = np.mod(s, self.length)
        k = np.clip(np.rint(s / _PROFILE_DS).astype(np.int64), 0, self._grid_s.size - 1)
        return side * self._profile[idx, (side > 0).astype(np.int64), k]

    def _may_stand(self, xy: np.ndarray) -> np.ndarray:
        """``(K,)``: the points ``xy`` (K, 2) [m] are waypoints a wanderer may pick: at least
        ``min_offset`` from the centre line and, with a goal clearance, that far from the
        goal."""
        ok = point_segment_distance(xy, self._segs) >= self.config.min_offset
        if self._goal is not None:
            d = np.hypot(xy[:, 0] - self._goal[0], xy[:, 1] - self._goal[1])
            ok &= d >= self.config.goal_clearance
        return ok

    def _in_sight(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``(K,)``: the straight walks ``a -> b[k]`` stay ``radius`` clear of walls/clutter."""
        d = np.hypot(b[:, 0] - a[0], b[:, 1] - a[1])
        k = max(2, math.ceil(float(d.max(initial=0.0)) / _SIGHT_STEP) + 1)
        t = np.linspace(0.0, 1.0, k)[None, :, None]
        pts = a[None, None, :] + t * (b - a)[:, None, :]
        return self._free(pts.reshape(-1, 2), self.config.radius).reshape(-1, k).all(axis=1)

    # --- placement ----------------------------------------------------------------------------

    def _free_sample(self, n: int) -> np.ndarray:
        """``free_map.free_space_sample(rng, n, radius)`` with the compiled test."""
        r = self.config.radius

        def free(pts: np.ndarray, need: int) -> np.ndarray:
            return pts[self._free(pts, r)]

        return sample_free_points(self.rng, n, self.map.bounds, free, self.map.name, r)

    def _candidates(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """``(xy (K, 2), s (K,))`` placement candidates for person ``i``."""
        rng = self.rng
        if self.modes[i] == BESIDE:
            s = rng.uniform(0.0, self.lane_end, _BATCH)
            idx = np.full(_BATCH, i)
            o = self._lane_at(idx, np.full(_BATCH, self.side[i]), s)
            return self._point(s, o), s
        xy = self._free_sample(_BATCH)
        return xy[self._may_stand(xy)], np.zeros(0)

    def _place(self, start: np.ndarray) -> None:
        cfg = self.config
        r = cfg.radius
        for i in range(cfg.count):
            for _ in range(_BATCHES):
                xy, s = self._candidates(i)
                ok = self._free(xy, r) if xy.shape[0] else np.zeros(0, dtype=bool)
                ok &= np.hypot(xy[:, 0] - start[0], xy[:, 1] - start[1]) >= cfg.start_clearance
                if i:
                    d = np.hypot(
                        xy[:, None, 0] - self.positions[None, :i, 0],
                        xy[:, None, 1] - self.positions[None, :i, 1],
                    )
                    ok &= np.all(d >= 2.0 * r + cfg.gap, axis=1)
                hit = np.flatnonzero(ok)
                if hit.size:
                    j = int(hit[0])
                    self.positions[i] = xy[j]
                    if self.modes[i] == BESIDE:
                        self.s[i] = s[j]
                        self.o[i] = self._lane_at(
                            np.array([i]), self.side[i : i + 1], s[j : j + 1]
                        )[0]
                    else:
                        self.goal[i] = self._new_goal(xy[j])
                    break
            else:
                raise ValueError(
                    f"world.people.count = {cfg.count}: only {i} people of radius {r} [m] fit "
                    f"in the free space of map {self.map.name!r} (gap {cfg.gap} [m], "
                    f"{cfg.start_clearance} [m] clear of the start); lower world.people.count"
                )

    def _new_goal(self, at: np.ndarray, away_from: np.ndarray | None = None) -> np.ndarray:
        """A waypoint within ``wander_range`` of ``at``, free, off the path (and the goal) and in
        sight (and, given ``away_from``, one whose straight walk gets ever farther from that
        point, within ``aside_range`` if that is set); ``at`` itself if none of ``_BATCH``
        candidates is (the walker then pauses again)."""
        cfg = self.config
        reach = cfg.wander_range
        if away_from is not None and cfg.aside_range > 0.0:
            reach = cfg.aside_range
        cand = at + self.rng.uniform(-reach, reach, (_BATCH, 2))
        if away_from is not None:
            cand = cand[(cand - at) @ (at - away_from) > 0.0]
        cand = cand[self._free(cand, cfg.radius)]
        cand = cand[self._may_stand(cand)]
        for lo, hi in ((0, 2), (2, 8)):  # the first two, then six more: mostly one test
            if cand.shape[0] > lo:
                ok = np.flatnonzero(self._in_sight(at, cand[lo:hi]))
                if ok.size:
                    return cand[lo + int(ok[0])].copy()
        return at.copy()

    # --- pymunk and stepping ------------------------------------------------------------------

    def add_to_space(self, space: pymunk.Space) -> None:
        """One kinematic body with a disc (``COLLISION_PERSON``) per person (once: the people
        belong to one world)."""
        if self.bodies:
            raise ValueError("these People are already in a world's space; build new ones")
        for (x, y), r in zip(self.positions.tolist(), self.radii.tolist(), strict=True):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            body.position = (x, y)
            shape = pymunk.Circle(body, r)
            shape.collision_type = COLLISION_PERSON
            shape.friction = 0.5
            space.add(body, shape)
            self.bodies.append(body)

    def step(self, period: float, robot_xy: np.ndarray) -> None:
        """Walk everyone for ``period`` [s] with the robot at ``robot_xy`` [m]; set each body's
        position (now) and velocity (for the coming substeps)."""
        cfg = self.config
        n = cfg.count
        if n == 0:
            return
        u = self.rng.random((n, 3))
        arrived = walk_step(
            period, float(robot_xy[0]), float(robot_xy[1]), cfg.yield_distance, cfg.keep_clear,
            u, self.modes, self.s, self.o, self.dir, self.side, self.crossing, self.dwell,
            self.speed, self.positions, self._old, self.velocities, self.goal, self._arrived,
            self._profile, _PROFILE_DS, self._cum, self._pts, self._nrm, self._seg_len,
            self.lane_end, self.closed, self._cos_cross, self._sin_cross, cfg.dwell_prob,
            cfg.dwell_max, -math.expm1(-cfg.cross_rate * period),
        )  # fmt: skip
        if arrived:
            for j in np.flatnonzero(self._arrived):
                away = self._arrived[j] == 2 or self._away[j]
                self._arrive(int(j), u, robot_xy if away else None)
        old = self._old
        if not self.bodies:  # not (yet) in a space
            return
        for body, (x, y), (vx, vy) in zip(
            self.bodies, old.tolist(), self.velocities.tolist(), strict=True
        ):
            ptr = _handle(body)
            _set_position(ptr, (x, y))
            _set_velocity(ptr, (vx, vy))

    def _step_beside_numpy(
        self, i: np.ndarray, period: float, u: np.ndarray, far: np.ndarray
    ) -> None:
        """The beside-walkers ``i`` for ``period`` [s] in numpy: the reference of the compiled
        :func:`~mobrob_gym.world.people_kernels.beside_step` that :meth:`step` runs. ``u``:
        the step's ``(N, 3)`` uniforms (crossing start, pause, pause length); ``far``: the
        robot is beyond ``yield_distance``."""
        cfg = self.config
        spd = self.speed[i]
        cr = self.crossing[i]
        ca, sa = math.cos(cfg.cross_angle), math.sin(cfg.cross_angle)
        s = self.s[i] + np.where(cr, ca, 1.0) * spd * period * self.dir[i]
        if self.closed:
            s = np.mod(s, self.length)
        else:
            end = self.lane_end
            low, high = s < 0.0, s > end
            s = np.where(low, -s, np.where(high, 2.0 * end - s, s))
            self.dir[i] = np.where(low | high, -self.dir[i], self.dir[i])
            s = np.clip(s, 0.0, end)
        side = np.where(cr, -self.side[i], self.side[i])  # a crossing walker heads across
        target = self._lane_at(i, side, s)
        step = np.where(cr, sa, 1.0) * spd * period
        o_old = self.o[i]
        o = o_old + np.clip(target - o_old, -step, step)
        on_line = cr & (np.sign(o) != np.sign(o_old))
        pause = on_line & (u[i, 1] < cfg.dwell_prob) & far[i]
        self.dwell[i] = np.where(pause, u[i, 2] * cfg.dwell_max, self.dwell[i])
        arrived = cr & (np.abs(o - target) <= 1e-9)
        self.side[i] = np.where(arrived, side, self.side[i])
        start = ~cr & (u[i, 0] < -math.expm1(-cfg.cross_rate * period)) & far[i]
        self.crossing[i] = (cr & ~arrived) | start
        self.s[i], self.o[i] = s, o
        self.positions[i] = self._point(s, o)

    def _step_wander(self, i: np.ndarray, period: float, u: np.ndarray) -> None:
        """The wanderers ``i`` for ``period`` [s] in numpy (a reference of the compiled
        :func:`~mobrob_gym.world.people_kernels.walk_step`)."""
        pos = self.positions[i]
        vec = self.goal[i] - pos
        dist = np.hypot(vec[:, 0], vec[:, 1])
        step = self.speed[i] * period
        arrive = dist <= step
        frac = np.where(arrive, 1.0, step / np.maximum(dist, 1e-12))[:, None]
        self.positions[i] = pos + frac * vec
        for j in i[arrive]:
            self._arrive(int(j), u)

    def _arrive(self, j: int, u: np.ndarray, blocked_by: np.ndarray | None = None) -> None:
        """Wanderer ``j`` is at its goal, or was kept off the robot at ``blocked_by`` [m]:
        pause, and pick the next waypoint (when blocked, one that leads away from the robot,
        after 0.5 s, as when none was found).

        A search that finds no waypoint leaves the walker where it is for 0.5 s; then it
        searches again, for the same kind of waypoint: a walker the robot blocked keeps looking
        for one away from it (``_away``), and a retry is no waypoint, so it brings no waypoint
        pause (``_retry``). Otherwise a walker blocked in a narrow corridor could stand beside a
        robot that waits for it for many seconds, one pause of up to ``pause_max`` after the
        other: the mutual standstill the keep-clear rule is there to prevent."""
        retry = bool(self._retry[j])
        self.goal[j] = self._new_goal(self.positions[j], blocked_by)
        stuck = bool(np.all(self.goal[j] == self.positions[j]))  # retry after a pause
        self._retry[j] = stuck
        self._away[j] = stuck and blocked_by is not None
        if blocked_by is not None or retry:
            pause = 0.5
        else:
            pause = max(u[j, 2] * self.config.pause_max, 0.5 if stuck else 0.0)
        self.dwell[j] = pause

    # --- reset --------------------------------------------------------------------------------

    def _state(self) -> tuple:
        arrays = (self.s, self.o, self.crossing, self.dwell, self.goal, self.positions,
                  self.dir, self.side)  # fmt: skip
        return (tuple(a.copy() for a in arrays), self.rng.bit_generator.state)

    def reset(self) -> None:
        """Back to the placement: positions, walking states and the Generator's state."""
        arrays, rng_state = self._initial
        (self.s, self.o, self.crossing, self.dwell, self.goal, self.positions,
         self.dir, self.side) = (a.copy() for a in arrays)  # fmt: skip
        self.rng.bit_generator.state = rng_state
        self.velocities = np.zeros_like(self.positions)
        self._retry[:] = False
        self._away[:] = False
        for body, (x, y) in zip(self.bodies, self.positions.tolist(), strict=False):
            body.position = (x, y)
            body.velocity = (0.0, 0.0)

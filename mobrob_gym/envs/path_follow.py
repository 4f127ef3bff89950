"""The path-following environment: a pymunk robot, its sensors, a localiser, and a path."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mobrob_gym.envs.description import EnvDescription, describe, make_layout
from mobrob_gym.envs.env_config import EnvConfig, config_for_reset, make_env_config
from mobrob_gym.envs.episode import (
    EpisodeSetup,
    advance,
    build_episode,
    seed_count,
    steering_reading,
)
from mobrob_gym.envs.episode_view import EpisodeView
from mobrob_gym.envs.observation import Observer
from mobrob_gym.envs.reward import compute_reward
from mobrob_gym.envs.scenarios import Kidnap
from mobrob_gym.envs.scene import Trails
from mobrob_gym.envs.termination import EpisodeEnd, Termination
from mobrob_gym.envs.tracking import PathTracker
from mobrob_gym.world import VehicleSpec, make_vehicle
from mobrob_gym.world.vehicle_base import clip_action

__all__ = ["EnvDescription", "PathFollowEnv", "describe"]

_NOT_ENDED = EpisodeEnd(False, False, False, False, False, False, False)


class PathFollowEnv(gym.Env):
    """Follow a path with a wheeled robot that knows only what its localiser believes.

    ## Description

    A wheeled robot (differential drive, tricycle steered in front or at the back, or
    Ackermann) lives in a pymunk 2D world with wheel slip and wall collisions. Its wheel
    encoders, gyro/compass, GPS and range scanner feed a localiser (Monte Carlo Localisation by
    default; dead reckoning, an EKF, or the true pose for ablation). The policy observes only
    the localiser's estimate, never the true pose; the reward is computed from the truth.

    In v1 (``realism="realistic"`` by default; ``"ideal"`` and ``"harsh"`` are the other
    levels) the world is not the map: people walk beside and across the path (kinematic
    bodies that block beams and can be hit), unmapped clutter stands beside it, the
    localiser's map has a mapping error (offset walls, a moved piece of furniture, a door
    shut in the map), the floor has wet and dusty patches and door thresholds, and the sensors
    are a low-cost robot's (a 5.5 Hz lidar with dropouts and spurious returns, a MEMS gyro, a
    disturbed compass, a steering sensor with backlash): :mod:`mobrob_gym.envs.realism`.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: ``[speed, turn]``. ``speed * max_speed`` is the forward speed
    setpoint [m/s] (negative: reverse). ``turn`` is the yaw-rate setpoint ``turn * max_turn``
    [rad/s] for differential drive and the steering-angle setpoint ``turn * max_turn`` [rad]
    for the steered vehicles (positive: the steered wheel turned counter-clockwise, which turns
    the robot left, except the rear-steered tricycle, which it turns right). Values outside
    [-1, 1] are clipped; NaN or inf raises ``ValueError`` (``world.vehicle_base.clip_action``).

    ## Observation Space

    A flat ``Box`` of float32 (or, with ``observation={"mode": "dict"}``, a ``Dict`` of the
    same fields). Every field is scaled into its bounds; decode with
    ``mobrob_gym.describe(env).layout.decode(obs)`` to get named fields in physical units.
    With the defaults (K = 8 points ahead at 0.25 m; rows 31 and 32-47 are in v1 only):

    | Num   | Observation                                       | Min | Max | Unit   |
    |-------|---------------------------------------------------|-----|-----|--------|
    | 0-15  | path_ahead: K (x, y) points ahead, est. robot frame | -1  | 1   | m      |
    | 16-17 | next_vertex: next break point, est. robot frame   | -1  | 1   | m      |
    | 18    | next_segment_heading: after the vertex, relative  | -1  | 1   | rad    |
    | 19    | cross_track_error (estimated, > 0: robot left)    | -1  | 1   | m      |
    | 20    | heading_error (path minus estimated heading)      | -1  | 1   | rad    |
    | 21    | speed (encoders)                                  | -1  | 1   | m/s    |
    | 22    | yaw_rate (encoders)                               | -1  | 1   | rad/s  |
    | 23    | steering_angle (v0: true; v1: steering sensor; 0 diff.) | -1 | 1 | rad    |
    | 24    | remaining path length (estimated; 1 = 5 m or more) | 0   | 1   | m      |
    | 25-27 | loc_std: std of x, y, theta of the estimate       | 0   | 1   | m, rad |
    | 28    | ess_fraction (MCL; 1 for the other localisers)    | 0   | 1   | -      |
    | 29-30 | prev_action                                       | -1  | 1   | -      |
    | 31    | stall_clock (v1; with episode.stall_observed)     | 0   | 1   | s      |
    | 32-47 | scan: 16 ranges (v1; observation.include_scan), the | 0   | 1   | m      |
    |       | last scan on steps without one (hold_scan), / 12 m  |     |     |        |

    v0 has 31 values (0-30); the stall clock and the scan are optional there. The v1 layout is
    the same at every realism level (the scan is scaled by ``observation.scan_range`` = 12 m,
    not the scanner's range), so a model trained at one level runs at the others.

    The scales are in ``mobrob_gym.envs.observation``; ``layout.table()`` prints the layout of
    any configuration; :class:`~mobrob_gym.envs.observation.Observer` builds it.

    ## Rewards

    From the true pose, per step: ``10 * progress [m] * band - 20 * cte^2 - 0.1 *
    heading_error^2 - 0.01 |a|^2 - 0.05 |a - a_prev|^2 - 0.1``, where ``band = max(0, 1 -
    |cte| / 0.25 m)`` for forward progress (progress pays in full only on the path), ``-20`` on
    a collision, ``-20`` on losing the track, ``+20`` on completing the path (weights in
    ``reward``, see :mod:`mobrob_gym.envs.reward`; terms in ``info["reward_terms"]``).

    ## Starting State

    At the start of the path (``start.offset`` in the path frame, plus the scenario's random
    offset), at rest. The localiser starts tracking around the nominal start with
    ``start.spread``, or globally (uniform over the map's free space).

    ## Episode End

    ``terminated``: the path is completed (``info["is_success"]``), a collision with a wall,
    clutter or a person (if ``episode.terminate_on_collision``; ``info["collision"]``, with
    ``info["collision_wall"]`` and ``info["collision_person"]`` saying which), or the track is
    lost (``info["lost"]``, with
    ``info["off_track"]``, ``info["lost_belief"]``, ``info["stalled"]`` saying which): the true
    cross-track error exceeds the corridor half-width plus ``episode.corridor_margin``, the
    localiser has no estimate, or the robot has stalled: more than ``episode.stall_time`` (10 s)
    have passed since its true progress last rose ``episode.stall_progress`` (0.1 m) above its
    level at the previous such rise (the stall clock: a ratchet, not a sliding window). A stall ends
    the episode as losing the track does, with its penalty, so standing still is no refuge.
    In v0 the policy does not see the stall clock, so the stall rule is not Markovian in the
    observation (a policy cannot tell 9.9 s of dawdling from 0.1 s). v0 keeps it so, for its
    shipped models; ``episode.stall_observed=True`` (for v1) adds the clock as the observation
    field ``stall_clock`` and keeps the rule a termination: a stall is a failure of the task
    (the robot stopped progressing), not the end of the time budget, and with the clock in
    the observation its penalty is predictable. ``truncated``: ``episode.time_limit`` (50 s)
    of simulated time, ``round(time_limit / control_dt)`` steps (:attr:`max_episode_steps`,
    1000 at the defaults) whatever ``physics.dt`` and ``substeps``; the ids are registered
    without a step limit (``gym.make(..., max_episode_steps=n)`` still adds a shorter one).
    Rules: :mod:`mobrob_gym.envs.termination`.

    ## Episode View

    ``env.unwrapped.episode_view`` (None before ``reset``) is a read-only
    :class:`~mobrob_gym.envs.episode_view.EpisodeView` of the current episode, for rendering,
    evaluation and benchmarks: time, estimate, sensor readings, true pose, the true and the
    estimated pose on the path, odometry, previous action, stall clock, and the episode's
    path, map, world (vehicle), sensors and localiser. It holds the truth: not for controllers.

    ## Arguments

    ``gym.make("mobrob_gym/PathFollow-v1", config=None, render_mode=None, **kwargs)``:
    ``config`` is a YAML path or mapping of :class:`~mobrob_gym.envs.env_config.EnvConfig`;
    keyword arguments override it (``vehicle=``, ``localiser=``, ``track=``, ``map=``,
    ``scenario=``, ``sensors=``, ``world=``, ``realism=``, ...). The version's and the realism
    level's presets lie under both, merged key by key (``sensors={"scanner": {"n_beams":
    32}}`` keeps the rest of the realistic scanner). ``reset(options=...)`` accepts ``track``,
    ``start_offset`` (along, left, heading), ``localiser_mode`` and ``scenario``
    (:func:`~mobrob_gym.envs.env_config.config_for_reset`).

    ## Version History

    - v0: first release. The world is exactly its map, the sensors are clean, a scan every
      step; kept bit for bit (``tests/envs/test_v0_frozen.py``), so results published on v0
      stay valid.
    - v1: the realistic world by default (``realism="realistic"``), because on v0 the belief
      is, for control, the truth: every agent succeeded and localisation separated none of
      them. The observation gains the stall clock (the stall rule becomes Markovian), the
      scan held between scans (a policy can see what is close, as the followers' safety stop
      does) and the steering sensor's reading instead of the true steering angle; a collision
      with a person ends the episode as one with a wall, counted apart in ``info``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(self, config: Any = None, render_mode: str | None = None, **kwargs: Any):
        super().__init__()
        self.config: EnvConfig = make_env_config(config, **kwargs)
        cfg = self.config
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        # each episode builds its own vehicle (episode.py); the env needs only the spec
        self.vehicle_spec: VehicleSpec = make_vehicle(cfg.vehicle.kind, cfg.vehicle.params).spec
        spec = self.vehicle_spec
        self.control_dt = cfg.physics.dt * cfg.substeps  # [s]
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.control_dt)}
        self._termination = Termination(cfg.episode, self.control_dt)
        self.observer = Observer(make_layout(cfg, spec))
        self.observation_layout = self.observer.layout
        self._measured_steering = cfg.observation.measured_steering and not spec.can_turn_in_place
        self.observation_space = self.observation_layout.space()
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._episode: EpisodeSetup | None = None
        self._renderer = None
        self._cache: dict[Any, Any] = {}
        self._trails = Trails()  # true and estimated positions, when rendering

    @property
    def max_episode_steps(self) -> int:
        """The time limit in steps, ``round(episode.time_limit / control_dt)``."""
        return self._termination.max_steps

    # ------------------------------------------------------------------ reset / step
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        cfg = config_for_reset(self.config, options)
        seeds = self.np_random.integers(0, 2**63 - 1, size=seed_count(cfg))
        if self._episode is not None:
            self._episode.world.close()  # lets pymunk free the old space (no leak per reset)
        self._episode = ep = build_episode(cfg, seeds, self._cache)
        self._t = 0.0
        self._steps = 0
        self._prev_action = (0.0, 0.0)
        self._kidnap = Kidnap(ep.scenario, ep.scenario_rng)
        self._pose = ep.world.vehicle.pose
        # the robot starts at the path's start (plus the offset along it): searching near it
        # keeps a start on a self-crossing (figure_eight) on the right leg
        s_start = float(cfg.start.offset[0])
        self._true_track = PathTracker(ep.path, self._pose, s_hint=s_start)
        tracking = cfg.start.localiser_mode == "tracking"
        est = ep.localiser.estimate()
        self._est_track = PathTracker(ep.path, est.pose, s_hint=s_start if tracking else None)
        self._termination.reset(self._true_track.progress)
        self._speed = self._yaw_rate = 0.0
        self._readings = ep.sensors.read(0.0, self.control_dt, self._pose, 0.0, ep.sensor_rng)
        self._steering = steering_reading(ep, self._measured_steering)
        ep.localiser.update(self._readings)
        self._estimate = ep.localiser.estimate()
        self._est_track.update(self._estimate.pose)
        self.observer.start_episode(ep.path)
        self._trails = Trails()
        return self._finish_step(_NOT_ENDED, (False, False), {})

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        a0, a1 = clip_action(action)
        ep = self._episode
        vehicle = ep.world.vehicle
        mean_yaw_rate = advance(ep, (a0, a1), self.config.substeps, self.control_dt)
        self._t += self.control_dt
        self._steps += 1
        if self._kidnap.due(self._t):
            self._true_track = self._kidnap.apply(
                ep.world, ep.path, self._true_track, ep.scenario_rng
            )
        wall, person = bool(ep.world.collided), bool(ep.world.collided_person)
        collision = wall or person
        increments = vehicle.read_increments()
        dx, dtheta = vehicle.odometry.motion_from_origin(increments)
        self._speed = dx / self.control_dt
        self._yaw_rate = dtheta / self.control_dt
        self._pose = pose = vehicle.pose  # the true pose, once per step
        readings = ep.sensors.read(self._t, self.control_dt, pose, mean_yaw_rate, ep.sensor_rng)
        self._readings = readings
        self._steering = steering_reading(ep, self._measured_steering)
        self._estimate = est = ep.localiser.step(increments, readings)  # predict, update, estimate
        progress_delta = self._true_track.update(pose)
        if est.valid:
            self._est_track.update(est.pose)
        true = self._true_track
        end = self._termination.check(
            self._t, self._steps, true, ep.path.corridor, est.valid, collision
        )
        reward, terms = compute_reward(
            self.config.reward, progress_delta, true.offset, true.heading_error, (a0, a1),
            self._prev_action, collision, end.lost, end.success,
        )  # fmt: skip
        self._prev_action = (a0, a1)
        obs, info = self._finish_step(end, (wall, person), terms)
        return obs, float(reward), end.terminated, end.truncated, info

    def _finish_step(self, end: EpisodeEnd, collisions: tuple[bool, bool], terms: dict[str, float]):
        """The observation and the info of the step (or reset) just made (``collisions``:
        with a wall or clutter, with a person); trail and render."""
        obs = self.observer.observe(
            self._estimate, self._est_track, (self._speed, self._yaw_rate, self._steering),
            self._prev_action, self._readings.ranges, self._termination.stall_clock(self._t),
        )  # fmt: skip
        info = step_info(
            self._pose, self._estimate, self._true_track, end, collisions, terms, self._t
        )
        if self.render_mode is not None:
            self._trails.record(info["true_pose"], info["estimated_pose"])
            if self.render_mode == "human":
                self.render()
        return obs, info

    # ------------------------------------------------------------------ the episode's world
    @property
    def episode_view(self) -> EpisodeView | None:
        """The current episode, read-only (see "Episode View"); None before ``reset``."""
        return None if self._episode is None else EpisodeView.of(self)

    def use_localiser(self, localiser: Any) -> None:
        """Run ``localiser`` instead of the episode's until the next ``reset`` (benchmarks:
        several localisers side by side on one episode)."""
        if self._episode is None:
            raise RuntimeError("call reset() before use_localiser()")
        self._episode.localiser = localiser

    def kidnap(self) -> None:
        """Teleport the robot at the next step as the ``kidnap`` scenario does (teleoperation)."""
        self._kidnap.at, self._kidnap.done = self._t, False

    @property
    def path(self):
        """The current episode's :class:`~mobrob_gym.paths.Path` (None before ``reset``)."""
        return None if self._episode is None else self._episode.path

    @property
    def map(self):
        """The current episode's :class:`~mobrob_gym.world.Map` (None before ``reset``)."""
        return None if self._episode is None else self._episode.map

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._episode is None:
            raise RuntimeError("call reset() before render()")
        from mobrob_gym.envs.scene import make_renderer, make_scene  # imports the renderer

        if self._renderer is None:
            self._renderer = make_renderer(self.config, self.render_mode, self.metadata)
        self._renderer.set_bounds(self._episode.map.bounds)
        return self._renderer.draw(make_scene(self.episode_view, self._trails.arrays()))

    def close(self):
        if self._episode is not None:
            self._episode.world.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state


def step_info(
    true_pose: np.ndarray,
    estimate: Any,
    true_track: PathTracker,
    end: EpisodeEnd,
    collisions: tuple[bool, bool],
    terms: dict[str, float],
    t: float,
) -> dict[str, Any]:
    """The ``info`` dict of a step (or a reset): the truth, the estimate, the end flags;
    ``collisions``: (with a wall or clutter, with a person) during the step."""
    wall, person = collisions
    true_pose = true_pose.copy()
    est_pose = np.array(estimate.pose, dtype=np.float64)
    return {
        "is_success": end.success,
        "true_pose": true_pose,
        "estimated_pose": est_pose,
        "localisation_error": math.hypot(
            float(true_pose[0] - est_pose[0]), float(true_pose[1] - est_pose[1])
        ),
        "cross_track_error": float(true_track.offset),
        "heading_error": float(true_track.heading_error),
        "progress": float(min(max(true_track.progress / true_track.path.length, 0.0), 1.0)),
        "collision": wall or person,
        "collision_wall": wall,
        "collision_person": person,
        "reward_terms": terms,
        "lost": end.lost,
        "lost_belief": end.lost_belief,
        "off_track": end.off_track,
        "stalled": end.stalled,
        "t": t,
    }

"""The environment's typed configuration: one frozen dataclass per subsystem, composed.

``make_env_config(config, **kwargs)`` is how ``gym.make(id, **kwargs)`` becomes an
:class:`EnvConfig`: ``config`` is a YAML path, a mapping or an ``EnvConfig``; keyword arguments
override it. Shortcuts, so the common cases read naturally::

    vehicle="ackermann"            -> vehicle.kind
    localiser="ekf"                -> localiser.name
    track="figure_eight"           -> track.name
    track={"waypoints": [...], "kind": "spline", "corridor": 0.5}  -> track.spec
    map="rooms"                    -> map.kind
    scenario="kidnap"              -> the named preset (see mobrob_gym.envs.scenarios)

Any other key maps onto the nested dataclasses (``sensors={"scanner": {"n_beams": 32}}``);
an unknown key raises ``ValueError`` naming it and the closest valid key.

``version`` (0, 1) and ``realism`` (``"ideal"``, ``"realistic"``, ``"harsh"``) name presets of
overrides (:mod:`mobrob_gym.envs.realism`) that lie *under* the config file and the kwargs:
``make_env_config(version=1, sensors={"scanner": {"n_beams": 32}})`` is the v1 default
(realistic) with 32 beams and the rest of the realistic scanner. A config given as an
:class:`EnvConfig` instance is taken as it is (it holds its values already); only ``kwargs``
are applied to it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mobrob_gym.config import (
    check_choice,
    check_in_range,
    check_int,
    check_nonneg,
    check_positive,
    from_mapping,
    load_yaml,
    replace_nested,
)
from mobrob_gym.envs.observation import ObservationConfig
from mobrob_gym.envs.realism import REALISM_LEVELS, VERSIONS, compose, merge
from mobrob_gym.envs.reward import RewardConfig
from mobrob_gym.envs.scenarios import ScenarioConfig, scenario_preset
from mobrob_gym.localisation import LocaliserConfig
from mobrob_gym.rendering.config import ViewConfig
from mobrob_gym.sensors import SensorsConfig
from mobrob_gym.world import VEHICLE_KINDS, PhysicsConfig
from mobrob_gym.world.realism import WorldRealismConfig

__all__ = [
    "RESET_OPTIONS",
    "EnvConfig",
    "EpisodeConfig",
    "MapConfig",
    "StartConfig",
    "TrackConfig",
    "VehicleConfig",
    "config_for_reset",
    "make_env_config",
]


@dataclass(frozen=True)
class VehicleConfig:
    """Which vehicle, and overrides of its parameter dataclass (see mobrob_gym.world)."""

    kind: str = "differential"  # differential | tricycle_front | tricycle_rear | ackermann
    params: Mapping[str, Any] | None = None  # overrides of the vehicle's parameters
    wheel_radius_error: float = 0.01  # std of each driven wheel's true radius relative to the
    # calibrated radius the encoders assume, drawn per episode (clipped at 3 std) [-]

    def __post_init__(self) -> None:
        check_in_range("vehicle.wheel_radius_error", self.wheel_radius_error, 0.0, 0.1)
        check_choice("vehicle.kind", self.kind, VEHICLE_KINDS)


@dataclass(frozen=True)
class TrackConfig:
    """The path to follow: a named track, a random one (new each episode), or explicit."""

    name: str = "random"  # a named track, "random" (smooth) or "random_polyline"
    scale: float = 1.0  # size multiplier of named tracks [-]
    corridor: float = 0.5  # corridor half-width [m]
    spec: Mapping[str, Any] | None = None  # explicit {"waypoints": ..., "kind": ...}
    random_length: float = 10.0  # length of random tracks [m]
    random_extent: float = 8.0  # random tracks stay in a square of this side [m]
    turn_radius_margin: float = 1.5  # random tracks' min radius = margin * vehicle's [-]

    def __post_init__(self) -> None:
        check_positive("track.scale", self.scale)
        check_nonneg("track.corridor", self.corridor, "m")
        check_positive("track.random_length", self.random_length, "m")
        check_positive("track.random_extent", self.random_extent, "m")
        check_positive("track.turn_radius_margin", self.turn_radius_margin)


@dataclass(frozen=True)
class MapConfig:
    """The map built around the track: walls and beacons (see mobrob_gym.world.maps)."""

    kind: str = "corridor"  # corridor | rooms | open | symmetric
    wall_distance: float = 1.0  # walls this far from the centre line (corridor maps) [m]
    params: Mapping[str, Any] | None = None  # further keyword arguments of the generator

    def __post_init__(self) -> None:
        check_positive("map.wall_distance", self.wall_distance, "m")


@dataclass(frozen=True)
class StartConfig:
    """Where the robot starts and what the localiser is told."""

    localiser_mode: str = "tracking"  # "tracking" (known start) or "global" (uniform)
    spread: tuple[float, float, float] = (0.05, 0.05, 0.03)  # initial belief std [m, m, rad]
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # true start offset in the path
    # frame at s=0: (along [m], left [m], heading [rad])

    def __post_init__(self) -> None:
        check_choice("start.localiser_mode", self.localiser_mode, ("tracking", "global"))
        for i, v in enumerate(self.spread):
            check_nonneg(f"start.spread[{i}]", v, "m" if i < 2 else "rad")


@dataclass(frozen=True)
class EpisodeConfig:
    """When an episode ends (see :mod:`mobrob_gym.envs.termination`)."""

    goal_tolerance: float = 0.3  # the path is completed within this of its end [m]
    corridor_margin: float = 0.5  # lost track: |cross-track| > corridor + margin [m]
    terminate_on_collision: bool = True  # a wall contact ends the episode
    stall_time: float = 10.0  # lost when progress grew < stall_progress in this long; 0: off [s]
    stall_progress: float = 0.1  # progress that resets the stall clock [m]
    time_limit: float = 50.0  # truncated after this much simulated time [s]
    stall_observed: bool = False  # the stall clock in the observation (field stall_clock)

    def __post_init__(self) -> None:
        check_positive("episode.goal_tolerance", self.goal_tolerance, "m")
        check_nonneg("episode.corridor_margin", self.corridor_margin, "m")
        check_nonneg("episode.stall_time", self.stall_time, "s")
        check_nonneg("episode.stall_progress", self.stall_progress, "m")
        check_positive("episode.time_limit", self.time_limit, "s")
        if not isinstance(self.stall_observed, bool):
            raise ValueError(
                f"episode.stall_observed must be true or false, got {self.stall_observed!r}"
            )
        if self.stall_observed and self.stall_time == 0.0:
            raise ValueError(
                "episode.stall_observed needs the stall rule on: episode.stall_time must be "
                "> 0 [s], got 0"
            )


@dataclass(frozen=True)
class EnvConfig:
    """The whole environment configuration."""

    vehicle: VehicleConfig = field(default_factory=VehicleConfig)
    localiser: LocaliserConfig = field(default_factory=LocaliserConfig)
    track: TrackConfig = field(default_factory=TrackConfig)
    map: MapConfig = field(default_factory=MapConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    start: StartConfig = field(default_factory=StartConfig)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    # what makes the world differ from its map (people, clutter, map error, floor patches);
    # the default is the v0 world (all off)
    world: WorldRealismConfig = field(default_factory=WorldRealismConfig)
    substeps: int = 5  # physics substeps per control step [-] (control period = substeps*dt)
    render_size: int = 600  # rendered frame side [px]
    render: ViewConfig = field(default_factory=ViewConfig)  # what frames show (never the episode)
    # the env's version (the id's -vN) and realism level: which presets make_env_config laid
    # under the user's values (mobrob_gym.envs.realism); set through make_env_config
    version: int = 0  # [-]
    realism: str = "ideal"  # ideal | realistic | harsh

    def __post_init__(self) -> None:
        check_int("substeps", self.substeps, 1)
        check_int("render_size", self.render_size, 64, unit="px")
        check_int("version", self.version, VERSIONS[0], VERSIONS[-1])
        check_choice("realism", self.realism, REALISM_LEVELS)


def expand_shortcuts(data: Mapping[str, Any]) -> dict[str, Any]:
    """Turn the string/waypoint shortcuts of the module docstring into nested mappings."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if key == "vehicle" and isinstance(value, str):
            value = {"kind": value}
        elif key == "localiser" and isinstance(value, str):
            value = {"name": value}
        elif key == "track" and isinstance(value, str):
            value = {"name": value}
        elif key == "track" and isinstance(value, Mapping) and "waypoints" in value:
            value = {"spec": dict(value), "name": "explicit"}
        elif key == "map" and isinstance(value, str):
            value = {"kind": value}
        elif key == "scenario" and isinstance(value, str):
            value = scenario_preset(value)
        out[key] = value
    return out


RESET_OPTIONS = ("track", "start_offset", "localiser_mode", "scenario")


def config_for_reset(config: EnvConfig, options: Mapping[str, Any] | None) -> EnvConfig:
    """The config of one episode: ``config`` with the ``reset(options=...)`` applied.

    ``track`` and ``scenario`` take the shortcuts of the module docstring; ``start_offset``
    (along [m], left [m], heading [rad]) is ``start.offset``; ``localiser_mode`` is
    ``start.localiser_mode``. An unknown option raises ``ValueError`` naming the closest one.
    """
    options = dict(options or {})
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        from mobrob_gym.config import closest_key_hint

        key = unknown[0]
        raise ValueError(f"unknown reset option {key!r}" + closest_key_hint(key, RESET_OPTIONS))
    overrides: dict[str, Any] = {k: options[k] for k in ("track", "scenario") if k in options}
    start: dict[str, Any] = {}
    if "start_offset" in options:
        start["offset"] = tuple(float(v) for v in options["start_offset"])
    if "localiser_mode" in options:
        start["localiser_mode"] = options["localiser_mode"]
    if start:
        overrides["start"] = start
    return replace_nested(config, expand_shortcuts(overrides)) if overrides else config


def make_env_config(
    config: str | Path | Mapping[str, Any] | EnvConfig | None = None, **kwargs: Any
) -> EnvConfig:
    """Build the :class:`EnvConfig` from a YAML path / mapping / config, then ``kwargs``, over
    the presets of its ``version`` and ``realism`` (see the module docstring)."""
    if isinstance(config, str | Path):
        config = load_yaml(config)
    if isinstance(config, EnvConfig):
        return replace_nested(config, expand_shortcuts(kwargs)) if kwargs else config
    if config is not None and not isinstance(config, Mapping):
        raise ValueError(
            f"config must be a YAML path, a mapping or an EnvConfig, got {type(config).__name__}"
        )
    user = merge(EnvConfig, expand_shortcuts(config or {}), expand_shortcuts(kwargs))
    return from_mapping(EnvConfig, compose(EnvConfig, user))

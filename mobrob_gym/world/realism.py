"""The realistic world, composed: people, unmapped clutter, a map error and floor patches.

``WorldRealismConfig`` bundles the parts' configs; its defaults switch everything off (the v0
world). :data:`REALISTIC` and :data:`HARSH` are parameter sets, each number with its source
(:data:`REALISM_PRESETS` names them). ``build_world_parts(cfg, world_map, path, rng, start_xy)``
draws one episode's parts from the true ``world_map`` (what a generator made): the clutter,
the localiser's map, the floor patches and the people, each from its own child Generator of
``rng`` (``rng.spawn(4)``, in that order), so that more people do not move the clutter.

How an episode uses the :class:`WorldParts`::

    World(parts.world_walls, vehicle, physics, Ground(mu, scenario patches + parts.patches),
          start, clutter=parts.clutter, people=parts.people)
    sensors = SensorSuite(sensors_cfg, parts.sensor_map)   # the world's walls and boxes
    see_world(sensors.scanner, world.obstacle_circles)      # ... and people, cylinders
    localiser = make_localiser(..., parts.localiser_map, sensors.scanner, ...)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobrob_gym.world.clutter import Clutter, ClutterConfig, place_clutter
from mobrob_gym.world.floor import FloorConfig, floor_patches
from mobrob_gym.world.ground import Patch
from mobrob_gym.world.map_error import MapError, MapErrorConfig, find_doorways, make_localiser_map
from mobrob_gym.world.map_geometry import centre_line, ring_edges
from mobrob_gym.world.map_model import Map
from mobrob_gym.world.people import People, PeopleConfig

__all__ = [
    "HARSH",
    "REALISM_PRESETS",
    "REALISTIC",
    "WorldParts",
    "WorldRealismConfig",
    "build_world_parts",
]


@dataclass(frozen=True)
class WorldRealismConfig:
    """What makes the world differ from its map (defaults: nothing, the v0 world)."""

    people: PeopleConfig = field(default_factory=PeopleConfig)
    clutter: ClutterConfig = field(default_factory=ClutterConfig)
    map_error: MapErrorConfig = field(default_factory=MapErrorConfig)
    floor: FloorConfig = field(default_factory=FloorConfig)

    def __post_init__(self) -> None:
        for name, cls in (
            ("people", PeopleConfig),
            ("clutter", ClutterConfig),
            ("map_error", MapErrorConfig),
            ("floor", FloorConfig),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(
                    f"world.{name} must be a {cls.__name__}, got {getattr(self, name)!r}"
                )

    @property
    def enabled(self) -> bool:
        """True when any part is on (the episode then needs :func:`build_world_parts`)."""
        return bool(
            self.people.count or self.clutter.count or self.map_error.enabled or self.floor.enabled
        )


# Sources of the preset numbers:
# - radius 0.2 m: half the 50th-percentile shoulder (biacromial) breadth of adult men, 400 mm
#   (US and British adults 19-65; Pheasant & Haslegrave, "Bodyspace", as tabulated in the
#   City University of Hong Kong's online anthropometry course); a 2-D scanner at knee to hip
#   height sees a narrower body, so the disc is on the large side.
# - speed 1.34 +- 0.26 m/s: free walking speed of pedestrians on the level (Weidmann 1993,
#   "Transporttechnik der Fussgaenger", ETH Zuerich, Schriftenreihe IVT 90).
# - wall offsets 0.02 m: the as-built walls within DIN 18202:2013 Table 3, row 6 (finished walls:
#   10 mm over 4 m) plus the quantisation of a 5 cm occupancy grid (0.05 / sqrt(12) = 14 mm,
#   ROS gmapping's default `delta`): sqrt(10^2 + 14^2) = 17 mm, rounded up. Harsh: one whole
#   5 cm grid cell.
# - wet floor 0.42: the least wet dynamic COF that ANSI A137.1-2012 (DCOF AcuTest) asks of level
#   interior floors expected to be walked on wet: a wet floor that just passes. Harsh 0.2: a
#   floor wet with detergent, far below the 0.5 slip-resistance criterion of ANSI A1264.2 that
#   Khaday et al. (Coatings 11, 1254, 2021) found detergent-wet ceramic floors to fail.
# - dusty floor 0.5, threshold 0.4: assumptions (no tyre-on-dust table found): between dry
#   (0.8) and wet; a threshold is a smooth metal saddle at most 13 mm high (ADA 2010 Standards,
#   404.2.5), so it is modelled as a traction loss, not a bump.
# - keep_clear 0.8 m (harsh 0.6 m) from the robot's centre (the footprint's, World.body_centre;
#   it had been the reference point, a front-steered vehicle's rear axle): people keep out of
#   each other's "personal distance", 0.45-1.2 m between bodies (Hall, The Hidden Dimension,
#   1966); with a 0.2 m person and the robot's ~0.3 m half-diagonal, 0.8 m leaves a 0.3 m gap,
#   inside Hall's near band (harsh 0.1 m: people who barely notice the robot).
# - counts, crossing rate (one crossing per person per 30 s, harsh 10 s), pauses, clutter
#   clearances, furniture shift (0.5 m: a desk or cabinet moved since the map was made):
#   assumptions of this benchmark, chosen to disturb the scan, not to block the path.
# - goal_clearance and aside_range stay 0 (off): keeping people 1.5 m from the goal and
#   letting a blocked wanderer step aside within 1 m turned 66 of the followers' 84 failed
#   leaderboard episodes into successes when replayed, but on leaderboards made again with
#   them 39 episodes stalled on a beside-walker standing at the shortened lane's end
#   (docs/baselines_results.md, "The dead end's own fix").
REALISTIC = WorldRealismConfig(
    people=PeopleConfig(count=4, radius=0.2, speed_mean=1.34, speed_std=0.26, keep_clear=0.8),
    clutter=ClutterConfig(count=4, path_clearance=0.6),
    map_error=MapErrorConfig(
        wall_offset_std=0.02, n_moved_furniture=1, furniture_shift=0.5, n_shut_doors=1
    ),
    floor=FloorConfig(n_wet=2, wet_mu=0.42, n_dusty=1, dusty_mu=0.5, thresholds=True),
)
HARSH = WorldRealismConfig(
    people=PeopleConfig(
        count=8,
        radius=0.2,
        speed_mean=1.34,
        speed_std=0.26,
        cross_rate=0.1,
        dwell_prob=0.3,
        keep_clear=0.6,
    ),
    clutter=ClutterConfig(count=8, path_clearance=0.6),
    map_error=MapErrorConfig(
        wall_offset_std=0.05, n_moved_furniture=2, furniture_shift=1.0, n_shut_doors=2
    ),
    floor=FloorConfig(n_wet=4, wet_mu=0.2, n_dusty=2, dusty_mu=0.35, thresholds=True),
)
REALISM_PRESETS: dict[str, WorldRealismConfig] = {
    "off": WorldRealismConfig(),
    "realistic": REALISTIC,
    "harsh": HARSH,
}


@dataclass(frozen=True, eq=False)
class WorldParts:
    """One episode's realistic world (see the module docstring).

    Attributes:
        world_walls: ``(W, 4)`` the world's walls (the true map's) [m].
        sensor_map: the world as a map for the sensors: walls plus the clutter boxes' edges
            (the people and cylinders come through ``World.obstacle_circles``).
        free_map: the world's free space for walkers: walls and all clutter as walls, the
            clutter outlines as holes of the region.
        localiser_map: the map the localiser gets.
        map_error: how ``localiser_map`` was made (offsets, moved furniture, shut doors).
        clutter: the unmapped clutter.
        people: the pedestrians, or None.
        patches: floor patches for the ground.
        doorways: ``(D, 4)`` the doorways on the path [m].
    """

    world_walls: np.ndarray
    sensor_map: Map
    free_map: Map
    localiser_map: Map
    map_error: MapError
    clutter: Clutter
    people: People | None
    patches: tuple[Patch, ...]
    doorways: np.ndarray


def centre_polyline(path: Any, ds: float = 0.05) -> tuple[np.ndarray, bool]:
    """``(points (M, 2), closed)``: the densely sampled centre line, a closed one with its first
    point repeated at the end."""
    pts, closed, _ = centre_line(path, ds)
    return (np.vstack((pts, pts[:1])) if closed else pts), closed


def build_world_parts(
    cfg: WorldRealismConfig,
    world_map: Map,
    path: Any,
    rng: np.random.Generator,
    start_xy: tuple[float, float] | np.ndarray = (math.inf, math.inf),
    path_clearance: float = 1.0,
) -> WorldParts:
    """Draw one episode's parts (see the module docstring); ``path_clearance`` [m]: how close
    to the centre line a moved piece of furniture may come (the map's wall distance)."""
    rng_clutter, rng_map, rng_floor, rng_people = rng.spawn(4)
    centre, closed = centre_polyline(path)
    start = np.asarray(start_xy, dtype=np.float64).reshape(2)
    clutter = place_clutter(cfg.clutter, world_map, centre, rng_clutter, start)
    walls = np.asarray(world_map.walls, dtype=np.float64)
    boxes = clutter.segments()
    sensor_map = world_map
    free_map = world_map
    if len(clutter):
        sensor_map = Map(np.vstack((walls, boxes)), world_map.landmarks, world_map.bounds,
                         world_map.name, world_map.region)  # fmt: skip
        rings = clutter.rings()
        free_map = Map(np.vstack((walls, ring_edges(rings))), world_map.landmarks,
                       world_map.bounds, world_map.name, (*world_map.region, *rings))  # fmt: skip
    map_error = make_localiser_map(world_map, centre, cfg.map_error, rng_map, path_clearance)
    doorways = find_doorways(world_map, centre) if cfg.floor.thresholds else np.zeros((0, 4))
    patches = floor_patches(cfg.floor, centre, doorways, rng_floor)
    people = None
    if cfg.people.count:
        people = People(cfg.people, free_map, centre, closed, rng_people, start)
    return WorldParts(
        walls, sensor_map, free_map, map_error.localiser_map, map_error, clutter, people,
        patches, doorways,
    )  # fmt: skip

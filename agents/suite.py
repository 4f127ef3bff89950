"""Benchmark suites: the grid of env settings every agent is evaluated on, with fixed seeds.

A suite YAML (``configs/benchmark/*.yaml``)::

    name: default
    env_id: mobrob_gym/PathFollow-v1           # the default world (default_v0.yaml: v0)
    tracks: [s_curve, figure_eight, hairpin]   # held out: training uses random tracks
    vehicles: [differential]
    localisers: [mcl]
    scenarios: [nominal]                       # optional axis (mobrob_gym.envs.scenarios)
    episodes: 3                                # per cell [-]
    base_seed: 10_000                          # episode i of a cell is reset with base_seed + i
    max_episode_steps: null                    # null: the env's own (episode.time_limit) [steps]
    env_kwargs: {}                             # passed to gym.make for every cell

A cell is one (track, vehicle, localiser, scenario) combination; every agent sees the same
cells with the same seeds, so their metrics compare like for like.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.errors import UsageError
from mobrob_gym.config import closest_key_hint, load_yaml

__all__ = [
    "DEFAULT_SUITE",
    "BenchmarkSuite",
    "Cell",
    "load_suite",
    "registered_vehicle",
    "repo_root",
    "resolve_path",
    "with_env_id",
]


def repo_root() -> Path:
    """The checkout holding ``agents/`` (where ``configs/`` and ``benchmarks/`` live)."""
    return Path(__file__).resolve().parents[1]


DEFAULT_SUITE = repo_root() / "configs" / "benchmark" / "default.yaml"


def resolve_path(path: str | Path) -> Path:
    """The one path rule of the CLI: a relative path is taken from the working directory,
    else from the checkout when it exists there (``configs/...``, ``models/...`` from
    anywhere); an absolute path as it is."""
    path = Path(path).expanduser()
    if not path.exists() and not path.is_absolute() and (repo_root() / path).exists():
        return repo_root() / path
    return path


@dataclass(frozen=True)
class Cell:
    """One combination of the suite's axes."""

    track: Any  # a track name or an explicit {"waypoints": ...} mapping
    vehicle: str
    localiser: str
    scenario: str | None = None  # None: the env's default (nominal)

    @property
    def label(self) -> str:
        track = self.track if isinstance(self.track, str) else "explicit"
        parts = [track, self.vehicle, self.localiser]
        if self.scenario is not None:
            parts.append(self.scenario)
        return "/".join(parts)

    def env_kwargs(self) -> dict[str, Any]:
        kwargs: dict[str, Any] = {
            "track": self.track,
            "vehicle": self.vehicle,
            "localiser": self.localiser,
        }
        if self.scenario is not None:
            kwargs["scenario"] = self.scenario
        return kwargs


def _as_list(name: str, value: Any) -> list[Any]:
    if isinstance(value, str | Mapping):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        raise UsageError(f"suite {name} must be a non-empty list, got {value!r}")
    return list(value)


@dataclass(frozen=True)
class BenchmarkSuite:
    """Tracks x vehicles x localisers x scenarios, ``episodes`` seeds each (module docstring)."""

    name: str = "default"
    env_id: str = "mobrob_gym/PathFollow-v1"  # a suite YAML without env_id: the default world
    tracks: tuple[Any, ...] = ("s_curve", "figure_eight", "hairpin")
    vehicles: tuple[str, ...] = ("differential",)
    localisers: tuple[str, ...] = ("mcl",)
    scenarios: tuple[str, ...] | None = None  # None: the env's default scenario
    episodes: int = 3  # episodes per cell [-]
    base_seed: int = 10_000  # episode i of a cell is reset with seed base_seed + i [-]
    max_episode_steps: int | None = None  # a step limit on top of episode.time_limit [steps]
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("tracks", "vehicles", "localisers"):
            object.__setattr__(self, key, tuple(_as_list(key, getattr(self, key))))
        if self.scenarios is not None:
            object.__setattr__(self, "scenarios", tuple(_as_list("scenarios", self.scenarios)))
        for key in ("episodes", "base_seed"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < (key == "episodes"):
                hint = " (PyYAML reads 1e4 as a string: write 10_000)" * isinstance(value, str)
                raise UsageError(
                    f"suite {key} must be an integer >= {int(key == 'episodes')}, "
                    f"got {value!r}{hint}"
                )
        if self.max_episode_steps is not None and (
            not isinstance(self.max_episode_steps, int) or self.max_episode_steps < 1
        ):
            raise UsageError(
                f"suite max_episode_steps must be an integer >= 1 [steps], "
                f"got {self.max_episode_steps!r}"
            )
        clash = {"track", "vehicle", "localiser", "scenario"} & set(self.env_kwargs)
        if clash:
            raise UsageError(
                f"suite env_kwargs must not set {sorted(clash)}: they are the "
                "suite's axes (tracks, vehicles, localisers, scenarios)"
            )

    def cells(self) -> list[Cell]:
        """Every combination, tracks varying slowest."""
        scen = self.scenarios if self.scenarios is not None else (None,)
        return [
            Cell(t, v, loc, s)
            for t, v, loc, s in itertools.product(self.tracks, self.vehicles, self.localisers, scen)
        ]

    def seeds(self) -> list[int]:
        return [self.base_seed + i for i in range(self.episodes)]

    def named_tracks(self) -> set[str]:
        return {t for t in self.tracks if isinstance(t, str)}

    def replace(self, **changes: Any) -> BenchmarkSuite:
        """A copy with some fields changed (None values are ignored)."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return dataclasses.replace(self, **changes)


def load_suite(path: str | Path | None = None) -> BenchmarkSuite:
    """Read a suite YAML (``configs/benchmark/default.yaml`` when None).

    A relative path that is not found from the working directory is tried from the checkout
    (:func:`resolve_path`).
    """
    path = resolve_path(path) if path is not None else DEFAULT_SUITE
    if not path.is_file():
        raise FileNotFoundError(f"benchmark suite not found: {path} (see configs/benchmark/)")
    data = load_yaml(path)
    valid = {f.name for f in dataclasses.fields(BenchmarkSuite)}
    for key in data:
        if key not in valid:
            raise UsageError(f"{path}: unknown suite key {key!r}" + closest_key_hint(key, valid))
    data.setdefault("name", path.stem)
    return BenchmarkSuite(**data)


def registered_vehicle(env_id: str) -> str | None:
    """The vehicle an env id registers (its ``vehicle`` kwarg), or None for an id that takes
    any (``mobrob_gym/PathFollow-v0``: differential unless told otherwise)."""
    import gymnasium as gym

    import mobrob_gym  # noqa: F401  (registers the ids)

    try:
        spec = gym.spec(env_id)
    except gym.error.Error:
        return None
    vehicle = spec.kwargs.get("vehicle")
    if isinstance(vehicle, Mapping):
        vehicle = vehicle.get("kind")
    return str(vehicle) if vehicle is not None else None


def with_env_id(
    suite: BenchmarkSuite, env_id: str | None = None, vehicles: Any = None
) -> BenchmarkSuite:
    """``suite`` on ``env_id`` (None: its own) and ``vehicles`` (None: see below).

    An id that registers a vehicle (``PathFollowAckermann-v0``) sets the suite's vehicles to
    it: its vehicle wins over the suite's list. Vehicles given with such an id must be that
    vehicle, else :class:`UsageError` (a conflicting pair). An id that registers none takes
    the given vehicles, else the suite's.
    """
    env_id = env_id or suite.env_id
    fixed = registered_vehicle(env_id)
    if vehicles is not None:
        vehicles = tuple(_as_list("vehicles", vehicles))
        if fixed is not None and set(vehicles) != {fixed}:
            others = ", ".join(v for v in vehicles if v != fixed)
            raise UsageError(
                f"{env_id} is the {fixed} robot, but the vehicle {others} was asked for: "
                f"drop --vehicle, or use an env id of that vehicle (mobrob_gym.VEHICLE_ENV_IDS)"
            )
    elif fixed is not None:
        vehicles = (fixed,)
    return suite.replace(env_id=env_id, vehicles=vehicles)

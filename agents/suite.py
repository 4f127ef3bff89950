"""Benchmark suites: the grid of env settings every agent is evaluated on, with fixed seeds.

A suite YAML (``configs/benchmark/*.yaml``)::

    name: default
    env_id: mobrob_gym/PathFollow-v0
    tracks: [s_curve, figure_eight, hairpin]   # held out: training uses random tracks
    vehicles: [differential]
    localisers: [mcl]
    scenarios: [nominal]                       # optional axis (mobrob_gym.envs.scenarios)
    episodes: 3                                # per cell [-]
    base_seed: 10_000                          # episode i of a cell is reset with base_seed + i
    max_episode_steps: null                    # null: the registered time limit [steps]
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

__all__ = ["DEFAULT_SUITE", "BenchmarkSuite", "Cell", "load_suite", "repo_root"]


def repo_root() -> Path:
    """The checkout holding ``agents/`` (where ``configs/`` and ``benchmarks/`` live)."""
    return Path(__file__).resolve().parents[1]


DEFAULT_SUITE = repo_root() / "configs" / "benchmark" / "default.yaml"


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
    env_id: str = "mobrob_gym/PathFollow-v0"
    tracks: tuple[Any, ...] = ("s_curve", "figure_eight", "hairpin")
    vehicles: tuple[str, ...] = ("differential",)
    localisers: tuple[str, ...] = ("mcl",)
    scenarios: tuple[str, ...] | None = None  # None: the env's default scenario
    episodes: int = 3  # episodes per cell [-]
    base_seed: int = 10_000  # episode i of a cell is reset with seed base_seed + i [-]
    max_episode_steps: int | None = None  # overrides the registered time limit [steps]
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("tracks", "vehicles", "localisers"):
            object.__setattr__(self, key, tuple(_as_list(key, getattr(self, key))))
        if self.scenarios is not None:
            object.__setattr__(self, "scenarios", tuple(_as_list("scenarios", self.scenarios)))
        for key in ("episodes", "base_seed"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < (key == "episodes"):
                raise UsageError(
                    f"suite {key} must be an integer >= {int(key == 'episodes')}, "
                    f"got {value!r} (PyYAML reads 1e4 as a string: write 10_000)"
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

    A relative path that is not found from the working directory is tried from the checkout.
    """
    path = Path(path) if path is not None else DEFAULT_SUITE
    if not path.is_file() and not path.is_absolute() and (repo_root() / path).is_file():
        path = repo_root() / path  # configs/benchmark/x.yaml from outside the checkout
    if not path.is_file():
        raise FileNotFoundError(f"benchmark suite not found: {path} (see configs/benchmark/)")
    data = load_yaml(path)
    valid = {f.name for f in dataclasses.fields(BenchmarkSuite)}
    for key in data:
        if key not in valid:
            raise UsageError(f"{path}: unknown suite key {key!r}" + closest_key_hint(key, valid))
    data.setdefault("name", path.stem)
    return BenchmarkSuite(**data)

"""Sweep files (``configs/sweep/*.yaml``): what ``mobrob sweep`` tunes, how, and on what.

A sweep file, read as data (nothing is eval-ed)::

    name: ppo                        # default: the file's stem; output in sweeps/<name>/
    kind: ppo                        # ppo (trials of mobrob train) or baseline
    base: configs/ppo/ppo_default.yaml   # ppo: the zoo-format config the trials start from
    env_id: mobrob_gym/PathFollow-v0     # ppo: its env id block (the only one if omitted)
    controller: pid                  # baseline: the follower tuned
    vehicles: [differential]         # baseline: one experiment per vehicle
    env_id: mobrob_gym/PathFollow-v0     # baseline: the env the suite runs on
    suite: configs/benchmark/validation.yaml   # scored here (default: the validation suite)
    overrides: {n_timesteps: 200_000, eval_freq: 25_000}   # fixed changes of the base block
    space:                           # dotted keys into the zoo block / the controller's Params
      learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      env_kwargs.reward.w_cross_track: {uniform: [5.0, 40.0]}
      n_epochs: {choice: [5, 10]}
      lookahead: {grid: [0.4, 0.6, 0.8]}    # grid values (algorithm: grid)
    search: {algorithm: optuna, num_samples: 16, seed: 0, max_concurrent: 2}
    #   baseline, optuna: start_from: untuned makes the first trial the hand-set parameters
    #   (the `<controller>:untuned` variant, clipped into the space), so the best is never
    #   worse than them on the sweep's suite
    scheduler: {kind: asha, grace_period: 1, reduction_factor: 2, max_t: 100}
    resources: {cpu: 1}              # per trial
    score: {success_rate: 1.0, cross_track_rms: -0.1}   # maximised

Domains: ``uniform``/``loguniform``/``quniform: [lo, hi(, q)]`` (floats), ``randint: [lo,
hi]`` (integers, ``hi`` excluded), ``choice: [...]`` (scalars), ``grid: [...]`` (every value,
``algorithm: grid``), or a plain value (fixed). Algorithms: ``optuna`` (Optuna's TPE sampler,
seeded), ``random`` (Tune's random sampling) and ``grid`` (the product of the grid values,
``num_samples`` times). The scheduler ``asha`` stops trials whose score is poor at a rung,
``fifo`` runs every trial to the end. The score is a weighted sum of the suite's overall
metrics (:data:`agents.evaluate.METRIC_KEYS`); the default ranks success first and uses the
cross-track RMS as a tie-break (0.1 per metre is less than one more success in 6 episodes
while the RMS stays under 1.6 m).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.errors import UsageError
from agents.evaluate import METRIC_KEYS
from agents.suite import repo_root
from mobrob_gym.config import closest_key_hint, load_yaml

__all__ = [
    "DEFAULT_SCORE",
    "SweepConfig",
    "load_sweep",
    "param_space",
    "score_of",
    "set_dotted",
]

DEFAULT_SCORE = {"success_rate": 1.0, "cross_track_rms": -0.1}
VALIDATION_SUITE = "configs/benchmark/validation.yaml"
KINDS = ("ppo", "baseline")
ALGORITHMS = ("optuna", "random", "grid")
SCHEDULERS = ("asha", "fifo")
DOMAINS = ("uniform", "loguniform", "quniform", "randint", "choice", "grid")
_KEYS = {"name", "kind", "base", "env_id", "controller", "vehicles", "suite", "overrides",
         "space", "search", "scheduler", "resources", "score"}  # fmt: skip
_SEARCH_KEYS = {"algorithm", "num_samples", "seed", "max_concurrent", "start_from"}
_SCHED_KEYS = {"kind", "grace_period", "reduction_factor", "max_t"}


def _positive_int(where: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise UsageError(f"{where} must be an integer >= {minimum}, got {value!r}")
    return value


def _check_keys(where: str, data: Mapping[str, Any], valid: set[str]) -> None:
    for key in data:
        if key not in valid:
            raise UsageError(f"{where}: unknown key {key!r}" + closest_key_hint(str(key), valid))


def _check_domain(key: str, spec: Any, algorithm: str) -> None:
    if not isinstance(spec, Mapping):
        return  # a fixed value
    if len(spec) != 1 or next(iter(spec)) not in DOMAINS:
        raise UsageError(
            f"space.{key} must be one of {{{', '.join(DOMAINS)}: [...]}} or a plain value, "
            f"got {dict(spec)!r}"
        )
    ((domain, args),) = spec.items()
    if not isinstance(args, list) or not args:
        raise UsageError(f"space.{key}.{domain} must be a non-empty list, got {args!r}")
    if domain in ("uniform", "loguniform", "quniform", "randint"):
        n = 3 if domain == "quniform" else 2
        if len(args) != n or not all(isinstance(a, int | float) for a in args):
            raise UsageError(f"space.{key}.{domain} must be [lo, hi{', q' if n == 3 else ''}]")
        if not args[0] < args[1] or (domain == "loguniform" and args[0] <= 0):
            raise UsageError(f"space.{key}.{domain} needs 0 < lo < hi (lo < hi), got {args}")
    if domain in ("choice", "grid") and not all(
        a is None or isinstance(a, bool | int | float | str) for a in args
    ):
        raise UsageError(f"space.{key}.{domain}: values must be numbers, strings or booleans")
    if (domain == "grid") != (algorithm == "grid"):
        raise UsageError(
            f"space.{key}: {domain!r} with search.algorithm {algorithm!r}: grid values go "
            "with algorithm: grid, and algorithm: grid takes only grid values (or fixed ones)"
        )


@dataclass(frozen=True)
class SweepConfig:
    """A parsed sweep file (see the module docstring for every field)."""

    name: str
    kind: str  # "ppo" or "baseline"
    space: Mapping[str, Any]
    base: str | None = None  # ppo: the zoo-format config
    env_id: str | None = None
    controller: str | None = None  # baseline
    vehicles: tuple[str, ...] = ("differential",)  # baseline: one experiment each
    suite: str = VALIDATION_SUITE
    overrides: Mapping[str, Any] = field(default_factory=dict)
    algorithm: str = "optuna"
    num_samples: int = 8  # trials (grid: repeats of the grid) [-]
    seed: int = 0  # the search algorithm's seed [-]
    max_concurrent: int | None = None  # trials at once; None: as many as the CPUs allow
    start_from: str | None = None  # baseline + optuna: "untuned": the first trial's values
    scheduler: str = "asha"
    grace_period: int = 1  # ASHA: reports before a trial may be stopped [-]
    reduction_factor: int = 2  # ASHA: keep 1 / this many at each rung [-]
    max_t: int = 100  # ASHA: most reports a trial makes [-]
    cpus_per_trial: float = 1.0  # [CPUs]
    score: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_SCORE))
    source: str | None = None  # the file it came from

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise UsageError(f"sweep kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if self.kind == "ppo" and not self.base:
            raise UsageError("a ppo sweep needs base: (a zoo-format config, configs/ppo/...)")
        if self.kind == "baseline":
            from agents.policies import baseline_names

            names = baseline_names()
            if self.controller not in names:
                raise UsageError(
                    f"a baseline sweep needs controller: one of {', '.join(names)}, got "
                    f"{self.controller!r}" + closest_key_hint(str(self.controller), names)
                )
        if self.algorithm not in ALGORITHMS:
            raise UsageError(
                f"search.algorithm must be one of {', '.join(ALGORITHMS)}, got {self.algorithm!r}"
            )
        if self.start_from is not None and (
            self.kind != "baseline" or self.algorithm != "optuna" or self.start_from != "untuned"
        ):
            raise UsageError(
                "search.start_from: only 'untuned', in a baseline sweep with algorithm optuna "
                f"(got {self.start_from!r} in a {self.kind} sweep with {self.algorithm}); "
                "remove it otherwise"
            )
        if self.scheduler not in SCHEDULERS:
            raise UsageError(
                f"scheduler.kind must be one of {', '.join(SCHEDULERS)}, got {self.scheduler!r}"
            )
        _positive_int("search.num_samples", self.num_samples)
        _positive_int("search.seed", self.seed, 0)
        if self.max_concurrent is not None:
            _positive_int("search.max_concurrent", self.max_concurrent)
        _positive_int("scheduler.grace_period", self.grace_period)
        _positive_int("scheduler.reduction_factor", self.reduction_factor, 2)
        _positive_int("scheduler.max_t", self.max_t)
        if not (isinstance(self.cpus_per_trial, int | float) and self.cpus_per_trial > 0):
            raise UsageError(f"resources.cpu must be > 0 [CPUs], got {self.cpus_per_trial!r}")
        if not self.space:
            raise UsageError("space: is empty; give at least one parameter to tune")
        for key, spec in self.space.items():
            _check_domain(key, spec, self.algorithm)
        for key, weight in self.score.items():
            if key not in METRIC_KEYS:
                raise UsageError(
                    f"score: unknown metric {key!r}" + closest_key_hint(key, METRIC_KEYS)
                )
            if isinstance(weight, bool) or not isinstance(weight, int | float):
                raise UsageError(f"score.{key} must be a number (its weight), got {weight!r}")


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and check a sweep file (a relative path is also tried from the checkout)."""
    path = Path(path)
    if not path.is_file() and not path.is_absolute() and (repo_root() / path).is_file():
        path = repo_root() / path
    if not path.is_file():
        raise FileNotFoundError(f"sweep file not found: {path} (see configs/sweep/)")
    data = dict(load_yaml(path) or {})
    _check_keys(str(path), data, _KEYS)
    search = dict(data.pop("search", None) or {})
    _check_keys(f"{path}: search", search, _SEARCH_KEYS)
    sched = dict(data.pop("scheduler", None) or {})
    _check_keys(f"{path}: scheduler", sched, _SCHED_KEYS)
    resources = dict(data.pop("resources", None) or {})
    _check_keys(f"{path}: resources", resources, {"cpu"})
    kwargs: dict[str, Any] = {"name": data.pop("name", path.stem), "source": str(path)}
    if "vehicles" in data:
        vehicles = data.pop("vehicles")
        kwargs["vehicles"] = tuple([vehicles] if isinstance(vehicles, str) else vehicles)
    for key in ("kind", "base", "env_id", "controller", "suite", "overrides", "space", "score"):
        if key in data:
            kwargs[key] = data.pop(key)
    if "algorithm" in search:
        kwargs["algorithm"] = search["algorithm"]
    for key in ("num_samples", "seed", "max_concurrent", "start_from"):
        if key in search:
            kwargs[key] = search[key]
    if "kind" in sched:
        kwargs["scheduler"] = sched["kind"]
    for key in ("grace_period", "reduction_factor", "max_t"):
        if key in sched:
            kwargs[key] = sched[key]
    if "cpu" in resources:
        kwargs["cpus_per_trial"] = resources["cpu"]
    if "kind" not in kwargs:
        raise UsageError(f"{path}: kind: is required (ppo or baseline)")
    if "space" not in kwargs:
        raise UsageError(f"{path}: space: is required (the parameters to tune)")
    return SweepConfig(**kwargs)


def param_space(config: SweepConfig) -> dict[str, Any]:
    """The Ray Tune search space of ``config.space`` (flat: dotted keys stay keys)."""
    from ray import tune

    out: dict[str, Any] = {}
    for key, spec in config.space.items():
        if not isinstance(spec, Mapping):
            out[key] = spec
            continue
        ((domain, args),) = spec.items()
        if domain == "uniform":
            out[key] = tune.uniform(float(args[0]), float(args[1]))
        elif domain == "loguniform":
            out[key] = tune.loguniform(float(args[0]), float(args[1]))
        elif domain == "quniform":
            out[key] = tune.quniform(float(args[0]), float(args[1]), float(args[2]))
        elif domain == "randint":
            out[key] = tune.randint(int(args[0]), int(args[1]))
        elif domain == "choice":
            out[key] = tune.choice(list(args))
        else:
            out[key] = tune.grid_search(list(args))
    return out


def start_points(config: SweepConfig, vehicle: str) -> list[dict[str, Any]]:
    """The trials a search starts from (``search.start_from``): ``[]``, or for ``untuned``
    one point, the ``<controller>:untuned`` parameters of ``vehicle`` for every searched key
    (a number clipped into its range; a ``choice`` value must be among the choices)."""
    if config.start_from is None:
        return []
    from baselines.registry import default_params

    params = default_params(f"{config.controller}:{config.start_from}", vehicle)
    point: dict[str, Any] = {}
    for key, spec in config.space.items():
        if not isinstance(spec, Mapping):
            continue
        value: Any = params
        for part in key.split("."):
            value = getattr(value, part)
        ((domain, args),) = spec.items()
        if domain in ("uniform", "loguniform", "quniform"):
            value = min(max(float(value), float(args[0])), float(args[1]))
        elif domain == "randint":
            value = min(max(int(value), int(args[0])), int(args[1]) - 1)
        elif value not in list(args):
            raise UsageError(
                f"search.start_from: the {config.start_from} {key} = {value!r} is not among "
                f"space.{key}'s values {list(args)!r}; add it there"
            )
        point[key] = value
    return [point]


def set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    """``data["a"]["b"] = value`` for ``key = "a.b"`` (creating the mappings on the way)."""
    parts = key.split(".")
    node = data
    for part in parts[:-1]:
        child = node.get(part)
        if not isinstance(child, Mapping):
            child = {}
        node[part] = child = dict(child)
        node = child
    node[parts[-1]] = value


def score_of(metrics: Mapping[str, float], weights: Mapping[str, float]) -> float:
    """The weighted sum of ``metrics``; -inf where a weighted metric is missing or NaN."""
    total = 0.0
    for key, weight in weights.items():
        value = metrics.get(key)
        if value is None or math.isnan(float(value)):
            return -math.inf
        total += float(weight) * float(value)
    return total

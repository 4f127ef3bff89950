"""The belief ablation: does a PPO policy use the localiser's belief (``loc_std``, ESS)?

The switch: ``zero_obs_fields: [loc_std, ess_fraction]`` in a PPO config's ``mobrob:``
section trains the same policy with those observation fields seen as exactly 0. It is built
into the policy (:class:`ZeroFieldsExtractor`, SB3's ``features_extractor_class``), after
VecNormalize: the saved ``model.zip`` carries it, so every evaluation (``mobrob eval``,
``mobrob compare``, the training's own validation) sees the ablated observation without any
wrapper, and the env, its observation space and the VecNormalize statistics stay those of
the full model. Field names are the env's observation layout's
(:class:`mobrob_gym.envs.observation.ObservationLayout`, ``mobrob_gym.describe(env).layout``).
With ``frame_stack: N`` the fields are zeroed in each of the N stacked observations.

The study (:func:`run_ablation`, ``python -m agents.belief_ablation``): for each training
seed, train the full model and the ablated one (same config, same seed), evaluate both on a
benchmark suite under MCL and the full one also under the oracle localiser; report each
metric's mean and spread (sample std) over the seeds, and the paired differences (full minus
ablated, full-under-MCL minus full-under-oracle) with their mean, std and the paired effect
size ``d = mean / std`` of the differences. Output: ``<out>/runs/<variant>_s<seed>/`` (the
training runs), ``<out>/per_seed.csv`` and ``<out>/summary.md``.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from agents.errors import UsageError

__all__ = [
    "BELIEF_FIELDS",
    "ZeroFieldsExtractor",
    "field_indices",
    "run_ablation",
    "stacked_indices",
    "summarise",
    "zeroing_policy_kwargs",
]

#: the belief the localiser reports, as observation fields
BELIEF_FIELDS = ("loc_std", "ess_fraction")
#: the metrics the study reports (agents.evaluate's overall metrics)
METRICS = ("success_rate", "mean_return", "cross_track_rms", "collision_rate")
#: the trained variants: the full model (also evaluated under the oracle) and the ablated one
VARIANTS = ("full", "ablated")


class ZeroFieldsExtractor(BaseFeaturesExtractor):
    """Flatten the (normalised) observation and set the entries ``zero_index`` to 0.

    Args:
        observation_space: the env's flat Box observation space.
        zero_index: indices into the flat observation that the policy sees as 0.
    """

    def __init__(self, observation_space: gym.spaces.Box, zero_index: Sequence[int]) -> None:
        size = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=size)
        idx = [int(i) for i in zero_index]
        if not idx or min(idx) < 0 or max(idx) >= size:
            raise ValueError(f"zero_index must be indices in [0, {size}), got {zero_index!r}")
        mask = torch.ones(size)
        mask[idx] = 0.0
        self.register_buffer("mask", mask)
        self.zero_index = tuple(idx)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return torch.flatten(observations, start_dim=1) * self.mask


def field_indices(layout: Any, fields: Sequence[str]) -> list[int]:
    """The flat indices of ``fields`` in ``layout`` (an ``ObservationLayout``); an unknown
    name raises :class:`UsageError` naming the layout's fields."""
    out: list[int] = []
    for name in fields:
        if name not in layout.fields:
            from mobrob_gym.config import closest_key_hint

            raise UsageError(
                f"zero_obs_fields: {name!r} is not a field of this env's observation "
                f"({', '.join(layout.names)})" + closest_key_hint(name, layout.names)
            )
        f = layout.fields[name]
        out += list(range(f.start, f.stop))
    return out


def _layout(env_id: str, env_kwargs: Mapping[str, Any]) -> tuple[Any, int]:
    """The env's observation layout and its flat observation size [-]."""
    import mobrob_gym
    from agents.vec import module_env_id

    env = gym.make(module_env_id(env_id), disable_env_checker=True, **dict(env_kwargs))
    try:
        return mobrob_gym.describe(env).layout, int(np.prod(env.observation_space.shape))
    finally:
        env.close()


def stacked_indices(index: Sequence[int], size: int, n_stack: int | None) -> list[int]:
    """``index`` (into one flat observation of ``size`` entries) in every frame of a
    ``VecFrameStack`` of ``n_stack`` such observations (None: no stack): a 1-D Box is stacked
    by concatenation along its last axis, frame ``k`` at ``[k * size, (k + 1) * size)``."""
    return [k * size + int(i) for k in range(n_stack or 1) for i in index]


def zeroing_policy_kwargs(config: Any, policy_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``policy_kwargs`` with :class:`ZeroFieldsExtractor` zeroing ``config.zero_obs_fields``
    (a :class:`~agents.ppo_config.PPOConfig`) in its env's observation layout, in every
    frame when the config stacks them (``frame_stack``, :func:`stacked_indices`)."""
    if "features_extractor_class" in policy_kwargs:
        raise UsageError(
            f"{config.env_id}: mobrob.zero_obs_fields sets the policy's features extractor; "
            "remove policy_kwargs.features_extractor_class"
        )
    layout, size = _layout(config.env_id, config.env_kwargs)
    index = stacked_indices(field_indices(layout, config.zero_obs_fields), size, config.frame_stack)
    return {
        **dict(policy_kwargs),
        "features_extractor_class": ZeroFieldsExtractor,
        "features_extractor_kwargs": {"zero_index": index},
    }


# ---------------------------------------------------------------- the study


def _stats(values: Sequence[float]) -> tuple[float, float]:
    arr = np.asarray(values, dtype=float)
    std = float(arr.std(ddof=1)) if arr.size > 1 else math.nan
    return float(arr.mean()), std


def summarise(rows: Sequence[Mapping[str, Any]]) -> str:
    """The Markdown summary of the per-seed rows (``seed``, ``variant`` in ``full``,
    ``ablated``, ``oracle``, and the :data:`METRICS`): mean ± std per variant, then the paired
    differences with their effect size."""
    by: dict[str, dict[int, Mapping[str, Any]]] = {}
    for row in rows:
        by.setdefault(str(row["variant"]), {})[int(row["seed"])] = row
    lines = ["| variant | " + " | ".join(METRICS) + " |", "|---" * (len(METRICS) + 1) + "|"]
    for variant, seeds in by.items():
        cells = [_stats([float(r[m]) for r in seeds.values()]) for m in METRICS]
        lines.append(f"| {variant} | " + " | ".join(f"{m:.3f} ± {s:.3f}" for m, s in cells) + " |")
    lines += ["", "| difference (paired by seed) | metric | mean | std | d = mean/std | n |",
              "|---|---|---:|---:|---:|---:|"]  # fmt: skip
    for a, b in (("full", "ablated"), ("full", "oracle")):
        if a not in by or b not in by:
            continue
        common = sorted(set(by[a]) & set(by[b]))
        for m in METRICS:
            diff = [float(by[a][s][m]) - float(by[b][s][m]) for s in common]
            mean, std = _stats(diff)
            d = mean / std if std and std > 0 else math.nan
            lines.append(f"| {a} − {b} | {m} | {mean:.3f} | {std:.3f} | {d:.2f} | {len(diff)} |")
    return "\n".join(lines) + "\n"


def _eval_file(run_dir: Path, loc: str) -> Path:
    return run_dir / f"ablation_eval_{loc}.json"


def _suite_key(suite: Any) -> str:
    return hashlib.sha256(repr(suite).encode()).hexdigest()


def _cached_eval(run_dir: Path, loc: str, suite: Any) -> dict[str, float] | None:
    """The metrics stored by an earlier evaluation of this run on this very suite (its
    ``repr``: cells, episodes, seeds, step limit), else None."""
    path = _eval_file(run_dir, loc)
    if not path.is_file():
        return None
    stored = json.loads(path.read_text())
    if stored.get("suite_sha256") != _suite_key(suite) or set(stored["metrics"]) != set(METRICS):
        return None
    return {m: float(stored["metrics"][m]) for m in METRICS}


def _store_eval(run_dir: Path, loc: str, suite: Any, metrics: Mapping[str, float]) -> None:
    data = {"suite_sha256": _suite_key(suite), "metrics": dict(metrics)}
    _eval_file(run_dir, loc).write_text(json.dumps(data, indent=1) + "\n")


def run_ablation(
    config: str | Path,
    seeds: Sequence[int],
    suite: str | Path,
    out: str | Path,
    *,
    env_id: str | None = None,
    fields: Sequence[str] = BELIEF_FIELDS,
    n_timesteps: int | None = None,
    episodes: int | None = None,
    max_episode_steps: int | None = None,
    overwrite: bool = False,
    variants: Sequence[str] = VARIANTS,
) -> list[dict[str, Any]]:
    """Train full and ablated models for each seed, evaluate them (module docstring); returns
    the per-seed rows and writes ``per_seed.csv`` and ``summary.md`` into ``out``.

    Resumable and parallel by seed: a run whose ``model.zip`` exists is not retrained (unless
    ``overwrite``), and each evaluation is stored beside its run
    (``ablation_eval_<localiser>.json``, keyed by the suite's ``repr``), so separate processes
    can train one seed each (``--seeds 0``, ``--seeds 1``, ... into the same ``out``) and a
    last call with all the seeds only collects them. ``variants`` (default both) splits a
    seed further: ``("full",)`` and ``("ablated",)`` in two processes train the pair side by
    side; the summary then holds the variants run in this call."""
    from agents.evaluate import evaluate
    from agents.policies import load_agent
    from agents.ppo_config import load_ppo_config
    from agents.suite import load_suite, with_env_id
    from agents.train import train

    if len(seeds) < 1:
        raise UsageError("run_ablation needs at least one seed (the study: 3 or more)")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown or not variants:
        raise UsageError(f"variants must be some of {', '.join(VARIANTS)}, got {list(variants)}")
    out = Path(out)
    base = load_ppo_config(config, env_id)
    if n_timesteps is not None:
        base = base.replace(n_timesteps=int(n_timesteps))
    bench = with_env_id(load_suite(suite), base.env_id).replace(
        episodes=episodes, max_episode_steps=max_episode_steps
    )

    rows: list[dict[str, Any]] = []
    for seed in seeds:
        for variant, zero in (("full", None), ("ablated", tuple(fields))):
            if variant not in variants:
                continue
            run_dir = out / "runs" / f"{variant}_s{seed}"
            cfg = base.replace(seed=int(seed), zero_obs_fields=zero)
            retrained = overwrite or not (run_dir / "model.zip").is_file()
            if retrained:
                train(cfg, run_dir, overwrite=True)
            agent = None
            locs = ("mcl", "oracle") if variant == "full" else ("mcl",)
            for loc in locs:
                cell_suite = bench.replace(localisers=(loc,))
                metrics = None if retrained else _cached_eval(run_dir, loc, cell_suite)
                if metrics is None:
                    agent = agent or load_agent(str(run_dir))
                    result = evaluate(agent, cell_suite, record="none")
                    metrics = {m: float(result.overall[m]) for m in METRICS}
                    _store_eval(run_dir, loc, cell_suite, metrics)
                name = "oracle" if loc == "oracle" else variant
                row = {"seed": int(seed), "variant": name, "run_dir": str(run_dir)}
                row.update(metrics)
                rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    (out / "per_seed.csv").write_text(buf.getvalue())
    header = (
        f"# Belief ablation: {base.env_id}, seeds {list(seeds)}, zeroed {list(fields)}\n\n"
        f"Config {config}, {base.n_timesteps} steps per run; suite {suite}"
        f"{f' ({episodes} episode(s) per cell)' if episodes else ''}. 'oracle' is the full model "
        "evaluated with the oracle localiser. Spread: sample std over seeds.\n\n"
    )
    (out / "summary.md").write_text(header + summarise(rows))
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    p = argparse.ArgumentParser(
        prog="python -m agents.belief_ablation", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--config", required=True, help="PPO config (configs/ppo/ppo_<vehicle>-v1.yaml)")
    p.add_argument("--env-id", default=None, help="its env id block (the only one if omitted)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="training seeds")
    p.add_argument("--suite", default="configs/benchmark/default.yaml", help="benchmark suite")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--fields", nargs="+", default=list(BELIEF_FIELDS), help="zeroed fields")
    p.add_argument("--n-timesteps", type=int, default=None, help="override the step budget")
    p.add_argument("--episodes", type=int, default=None, help="episodes per suite cell")
    p.add_argument("--max-episode-steps", type=int, default=None, help="suite step limit")
    p.add_argument("--overwrite", action="store_true", help="retrain runs already there")
    p.add_argument(
        "--variants",
        nargs="+",
        default=list(VARIANTS),
        choices=VARIANTS,
        help="train/evaluate only these (one process each: the pair side by side)",
    )
    a = p.parse_args(argv)
    run_ablation(a.config, a.seeds, a.suite, a.out, env_id=a.env_id, fields=a.fields,
                 n_timesteps=a.n_timesteps, episodes=a.episodes,
                 max_episode_steps=a.max_episode_steps, overwrite=a.overwrite,
                 variants=a.variants)  # fmt: skip
    print((Path(a.out) / "summary.md").read_text())


if __name__ == "__main__":
    main()

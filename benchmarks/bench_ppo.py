"""PPO end to end against SB3's own ceiling: env steps per second of ``mobrob train``.

Run::

    .venv/bin/python -m benchmarks.bench_ppo [--steps 40960] [--repeats 3] [--quick]
    .venv/bin/python -m benchmarks.bench_ppo --env-id mobrob_gym/PathFollow-v0 \
        mobrob_gym/PathFollow-v1          # both versions, interleaved

For every env id (default: ``mobrob_gym/PathFollow-v0``, the block ``mobrob train`` picks in
``configs/ppo/ppo_default.yaml``), ``--repeats`` times, one after the other in this process:

- **real**: :func:`agents.train.train` with the committed config (8 envs in its ``vec_env``,
  MCL, ``VecNormalize``, one torch thread, the episode log, the reward-term log, checkpoints
  and the held-out evaluation every ``eval_freq`` = 25k steps: what a user runs) for
  ``--steps`` env steps into a temporary run folder;
- **null** (the ceiling): the same PPO (same hyper-parameters, ``policy_kwargs``,
  ``VecNormalize``, ``n_envs`` SB3 ``DummyVecEnv`` envs, each in SB3's ``Monitor``, one torch
  thread) on :class:`NullEnv`: the real env's observation and action spaces, a fixed
  observation, zero reward, and episodes exactly as long as the real run's mean episode (of
  the same repeat), with plain ``model.learn`` and no callback of ours. It is what SB3 costs
  with an env that costs nothing.

and reports per run:

- **end to end** [env steps/s]: steps / wall time of ``model.learn`` (what ``mobrob train``
  reports; the real run's held-out evaluation inside it is included);
- **rollout** [s]: collecting the steps (env ``step`` and ``reset``, the policy's forward
  pass, ``VecNormalize``, the callbacks, the evaluation), of which **eval** [s] is the
  held-out evaluation, and **update** [s]: PPO's gradient epochs, from SB3's rollout
  callbacks;
- **per CPU second** [env steps/s]: steps / this process's CPU time from the start of
  training to its end (less sensitive to a loaded machine than the wall time; meaningful for
  the in-process ``dummy`` vector env only: a ``subproc`` worker's CPU time is not counted);
- **ratio** real / null: per repeat (both measured back to back, so machine load hits them
  alike), then the median and the spread (min-max) over repeats. The target is >= 0.5 (on
  the wall time).

An env id without a block in the config (v1 before its own config lands) trains with the
hyper-parameters of the config's first block, said in the output.

``--vec-env dummy subproc`` compares the vector envs, interleaved within each repeat (the
default is the config's); ``--env-alone`` adds the ``n_envs`` envs stepped by the config's
vector env with random actions in this process, for the share the env itself takes.

Median over repeats, with the spread (min-max).
"""

from __future__ import annotations

import argparse
import copy
import csv
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback

from agents.errors import UsageError
from agents.ppo_config import PPOConfig, env_ids_in, load_ppo_config
from agents.train import train
from agents.vec import make_env, make_vec_env

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "ppo" / "ppo_default.yaml"
DEFAULT_ENV_ID = "mobrob_gym/PathFollow-v0"


class _Phases(BaseCallback):
    """Wall time in rollouts and between them (the PPO update); this process's CPU time
    from the start of training to its end."""

    def __init__(self) -> None:
        super().__init__()
        self.rollout = 0.0
        self.update = 0.0
        self.cpu = 0.0
        self._t: float | None = None
        self._end: float | None = None
        self._cpu0 = 0.0

    def _on_training_start(self) -> None:
        self._cpu0 = time.process_time()

    def _on_training_end(self) -> None:
        self.cpu = time.process_time() - self._cpu0

    def _on_rollout_start(self) -> None:
        now = time.perf_counter()
        if self._end is not None:
            self.update += now - self._end
        self._t = now

    def _on_rollout_end(self) -> None:
        now = time.perf_counter()
        if self._t is not None:
            self.rollout += now - self._t
        self._end = now

    def _on_step(self) -> bool:
        return True


class NullEnv(gym.Env):
    """The ceiling's env: given spaces, a fixed observation (the middle of a ``Box``; a
    seeded sample otherwise; a new copy every call, as gymnasium's checker asks and the real
    env does), zero reward, ``terminated`` after ``episode_length`` steps, an empty ``info``."""

    def __init__(
        self, observation_space: spaces.Space, action_space: spaces.Space, episode_length: int
    ) -> None:
        if episode_length < 1:
            raise ValueError(f"episode_length must be >= 1 [steps], got {episode_length}")
        self.observation_space = observation_space
        self.action_space = action_space
        self.episode_length = int(episode_length)
        if isinstance(observation_space, spaces.Box):
            mid = (observation_space.low + observation_space.high) / 2.0
            self._obs: Any = mid.astype(observation_space.dtype)
        else:
            observation_space.seed(0)
            self._obs = observation_space.sample()
        self._t = 0

    def _fresh(self) -> Any:
        return self._obs.copy() if isinstance(self._obs, np.ndarray) else copy.deepcopy(self._obs)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._t = 0
        return self._fresh(), {}

    def step(self, action):
        self._t += 1
        return self._fresh(), 0.0, self._t >= self.episode_length, False, {}


def ceiling(config: PPOConfig, steps: int, episode_length: int, seed: int) -> dict[str, float]:
    """SB3's PPO of ``config`` on :class:`NullEnv` for ``steps`` env steps: its end to end
    [env steps/s], rollout and update [s]."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.ppo_config import build_ppo_kwargs

    probe = make_env(config.env_id, config.env_kwargs, config.max_episode_steps)
    obs_space, act_space = probe.observation_space, probe.action_space
    probe.close()
    torch.set_num_threads(1)
    set_random_seed(seed)
    venv: Any = DummyVecEnv(
        [lambda: Monitor(NullEnv(obs_space, act_space, episode_length))] * config.n_envs
    )
    venv.seed(seed)
    norm = config.normalize_kwargs()
    if norm is not None:
        venv = VecNormalize(venv, **norm)
    model = PPO(config.policy, venv, seed=seed, device="cpu", **build_ppo_kwargs(config))
    phases = _Phases()
    t0 = time.perf_counter()
    model.learn(steps, callback=phases)
    wall = time.perf_counter() - t0
    venv.close()
    return {"e2e": model.num_timesteps / wall, "cpu": model.num_timesteps / phases.cpu,
            "rollout": phases.rollout, "update": phases.update, "eval": 0.0,
            "episode": float(episode_length)}  # fmt: skip


def mean_episode_length(run_dir: Path, default: int) -> float:
    """The mean length of the episodes in ``run_dir/episodes.csv`` [steps]."""
    path = run_dir / "episodes.csv"
    if not path.is_file():
        return float(default)
    with path.open(newline="") as fh:
        lengths = [int(row["length"]) for row in csv.DictReader(fh)]
    return float(np.mean(lengths)) if lengths else float(default)


def real(config: PPOConfig, steps: int, seed: int, vec: str) -> dict[str, float]:
    """``mobrob train`` of ``config`` for ``steps`` env steps in a temporary folder."""
    with tempfile.TemporaryDirectory() as tmp:
        phases = _Phases()
        cfg = config.replace(n_timesteps=steps, seed=seed, vec_env=vec)
        res = train(cfg, Path(tmp) / "run", callbacks=[phases])
        episode = mean_episode_length(res.run_dir, 1000)
    return {"e2e": res.steps_per_second, "cpu": res.session_steps / phases.cpu,
            "rollout": phases.rollout, "update": phases.update, "eval": res.eval_time,
            "episode": episode}  # fmt: skip


def env_alone(config: PPOConfig, steps: int) -> float:
    """The ``n_envs`` envs alone in the config's vector env, random actions [steps/s]."""
    venv = make_vec_env(config.env_id, config.n_envs, config.env_kwargs, 0, config.vec_env)
    venv.reset()
    rng = np.random.default_rng(0)
    n = max(1, steps // config.n_envs)
    actions = rng.uniform(-0.2, 1.0, (n, config.n_envs, 2)).astype(np.float32)
    actions[..., 1] *= 0.3
    t0 = time.perf_counter()
    for a in actions:
        venv.step(a)
    dt = time.perf_counter() - t0
    venv.close()
    return n * config.n_envs / dt


def load_config(path: str, env_id: str) -> tuple[PPOConfig, str]:
    """The config's block for ``env_id``, else its first block's with ``env_id`` put in
    (and a note saying so)."""
    try:
        return load_ppo_config(path, env_id), ""
    except UsageError:
        ids = env_ids_in(path)
        if not ids:
            raise
        first = DEFAULT_ENV_ID if DEFAULT_ENV_ID in ids else ids[0]
        note = f" (no block for it: the hyper-parameters of {first})"
        return load_ppo_config(path, first).replace(env_id=env_id), note


_COLUMNS = (("e2e", 0), ("cpu", 0), ("rollout", 1), ("eval", 1), ("update", 1), ("episode", 0))


def _fmt(v: list[float], digits: int = 0) -> str:
    return f"{statistics.median(v):,.{digits}f} [{min(v):,.{digits}f}-{max(v):,.{digits}f}]"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=40_960, help="env steps per training")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one 16k-step training of each")
    ap.add_argument("--config", default=str(CONFIG))
    ap.add_argument("--env-id", nargs="+", default=[DEFAULT_ENV_ID], help="env id blocks")
    ap.add_argument(
        "--vec-env", nargs="+", default=None, choices=("dummy", "subproc"),
        help="vector env kinds to compare, one after the other per repeat (default: the config's)",
    )  # fmt: skip
    ap.add_argument("--env-alone", action="store_true", help="also the envs alone, random actions")
    args = ap.parse_args(argv)
    if args.quick:
        args.steps, args.repeats = 16_384, 1
    configs = {e: load_config(args.config, e) for e in args.env_id}
    kinds = args.vec_env or [configs[args.env_id[0]][0].vec_env]
    keys = [(e, k) for e in args.env_id for k in [*kinds, "null"]]
    rows: dict[tuple[str, str], list[dict[str, float]]] = {key: [] for key in keys}
    ratios: dict[tuple[str, str, str], list[float]] = {
        (e, k, c): [] for e in args.env_id for k in kinds for c in ("e2e", "cpu")
    }
    alone: dict[str, list[float]] = {e: [] for e in args.env_id}
    for r in range(args.repeats):
        for env_id, (base, _) in configs.items():  # interleaved: load hits every run alike
            for vec in kinds:
                rows[env_id, vec].append(real(base, args.steps, r, vec))
            length = max(1, round(rows[env_id, kinds[0]][-1]["episode"]))
            rows[env_id, "null"].append(ceiling(base, args.steps, length, r))
            for vec in kinds:
                for c in ("e2e", "cpu"):
                    ratios[env_id, vec, c].append(
                        rows[env_id, vec][-1][c] / rows[env_id, "null"][-1][c]
                    )
            if args.env_alone:
                alone[env_id].append(env_alone(base, args.steps // 2))
    print(f"PPO end to end against SB3's ceiling (null env), {args.config}, "
          f"{args.steps} steps x {args.repeats} repeats, interleaved")  # fmt: skip
    for env_id, (base, note) in configs.items():
        print(f"\n{env_id}{note}: {base.n_envs} envs, vec_env {base.vec_env}")
        print("| run | end to end [env steps/s] | per CPU second [env steps/s] | rollout [s] "
              "| of which eval [s] | update [s] | mean episode [steps] |")  # fmt: skip
        print("|---|---|---|---|---|---|---|")
        for vec in [*kinds, "null"]:
            runs = rows[env_id, vec]
            label = "null env (SB3's ceiling)" if vec == "null" else f"real ({vec})"
            cols = [_fmt([x[k] for x in runs], d) for k, d in _COLUMNS]
            print(f"| {label} | " + " | ".join(cols) + " |")
        for vec in kinds:
            wall, cpu = ratios[env_id, vec, "e2e"], ratios[env_id, vec, "cpu"]
            print(f"ratio real ({vec}) / null: **{_fmt(wall, 2)}** (target >= 0.5); "
                  f"per CPU second {_fmt(cpu, 2)}")  # fmt: skip
        if args.env_alone:
            print(f"the {base.n_envs} envs alone ({base.vec_env}, random actions): "
                  f"{_fmt(alone[env_id])} steps/s")  # fmt: skip


if __name__ == "__main__":
    main()

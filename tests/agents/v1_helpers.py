"""Shared by the v1 agent tests: the committed v1 PPO configs and a tiny-training override."""

from __future__ import annotations

from typing import Any

import mobrob_gym
from agents.suite import repo_root

V1_CONFIGS = {v: repo_root() / "configs" / "ppo" / f"ppo_{v}-v1.yaml"
              for v in mobrob_gym.V1_VEHICLE_ENV_IDS}  # fmt: skip
TINY_SUITE = str(repo_root() / "configs" / "benchmark" / "tiny.yaml")
TINY = dict(n_timesteps=256, n_envs=2, eval_freq=128, eval_episodes=1, eval_suite=TINY_SUITE,
            max_episode_steps=40, checkpoint_freq=0)  # fmt: skip
TINY_HYPER = {"n_steps": 64, "batch_size": 64, "n_epochs": 1}


def tiny(config: Any, **changes: Any) -> Any:
    """``config`` (a ``PPOConfig``) shrunk to a tiny training, with ``changes`` on top."""
    return config.replace(**TINY, hyperparams={**dict(config.hyperparams), **TINY_HYPER},
                          **changes)  # fmt: skip

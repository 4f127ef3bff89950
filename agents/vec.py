"""Vectorised training envs: picklable factories; DummyVecEnv or SubprocVecEnv.

- ``dummy``: :class:`LeanDummyVecEnv`, SB3's DummyVecEnv (every env in this process, the
  fastest measured here) without its deep copy of every step's infos.
- ``subproc``: SB3's SubprocVecEnv, one process per env (forkserver).

Scaling past one process is done with more runs, not more processes per run: several seeds
or sweep trials on Ray (:mod:`agents.ray_train`, :mod:`agents.ray_sweep`).

A SubprocVecEnv worker started by forkserver has not imported ``mobrob_gym`` (gymnasium 1.x
loads no plugins), so a bare ``mobrob_gym/...`` id would fail there with NameNotFound. The
factories use gymnasium's ``"module:id"`` form (``"mobrob_gym:mobrob_gym/PathFollow-v0"``),
which imports the module inside the worker first.
"""

from __future__ import annotations

import functools
import importlib.util
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

__all__ = ["LeanDummyVecEnv", "make_env", "make_vec_env", "module_env_id"]


class LeanDummyVecEnv(DummyVecEnv):
    """SB3's ``DummyVecEnv`` whose ``step`` returns a shallow copy of each env's ``info``
    instead of ``copy.deepcopy`` of them all.

    The envs are stepped and reset exactly as ``DummyVecEnv`` does (same calls, same order,
    same ``TimeLimit.truncated`` and ``terminal_observation`` keys, same observation, reward
    and done buffers), so training is the same to the last bit (tested). Only the returned
    info dicts differ in what they share: each is a new dict holding the env's values
    themselves. That is safe when an env returns new values every step, as mobrob_gym's do
    (its pose arrays and ``reward_terms`` are built afresh each step); the deep copy of 8 such
    infos (two pose arrays, a dict of terms, a dozen scalars each) took 3-5 % of a PPO
    rollout (12 % under cProfile; BENCHMARKS.md, issue 18). A user's ``env_wrapper`` that
    mutated a value it had already returned would show that change in earlier infos: use
    ``vec_env: subproc`` (whose infos are pickled) for such a wrapper.
    """

    def step_wait(self):  # type: ignore[override]
        for i in range(self.num_envs):
            obs, self.buf_rews[i], terminated, truncated, info = self.envs[i].step(self.actions[i])
            self.buf_infos[i] = info
            self.buf_dones[i] = done = terminated or truncated
            info["TimeLimit.truncated"] = truncated and not terminated
            if done:
                info["terminal_observation"] = obs
                obs, self.reset_infos[i] = self.envs[i].reset()
            self._save_obs(i, obs)
        infos = [dict(info) for info in self.buf_infos]
        return self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), infos


def module_env_id(env_id: str) -> str:
    """``"ns/Name-v0"`` -> ``"ns:ns/Name-v0"`` when ``ns`` is an importable module."""
    if ":" in env_id or "/" not in env_id:
        return env_id
    namespace = env_id.split("/", 1)[0]
    if importlib.util.find_spec(namespace) is None:
        return env_id
    return f"{namespace}:{env_id}"


def make_env(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    max_episode_steps: int | None = None,
    wrapper: Callable[[gym.Env], gym.Env] | None = None,
    monitor_kwargs: Mapping[str, Any] | None = None,
) -> gym.Env:
    """One training env wrapped in a Monitor (episode returns for SB3's logger), then in
    ``wrapper`` (the zoo's ``env_wrapper``; picklable for the process-based vec envs)."""
    env = gym.make(
        module_env_id(env_id),
        max_episode_steps=max_episode_steps,
        disable_env_checker=True,
        **dict(env_kwargs),
    )
    env = Monitor(env, **dict(monitor_kwargs or {}))
    return wrapper(env) if wrapper is not None else env


def make_vec_env(
    env_id: str,
    n_envs: int,
    env_kwargs: Mapping[str, Any],
    seed: int,
    vec_env: str = "dummy",
    max_episode_steps: int | None = None,
    wrapper: Callable[[gym.Env], gym.Env] | None = None,
    monitor_kwargs: Mapping[str, Any] | None = None,
) -> VecEnv:
    """``n_envs`` envs seeded ``seed, seed + 1, ...`` at their first reset."""
    factory: Callable[[], gym.Env] = functools.partial(
        make_env, env_id, dict(env_kwargs), max_episode_steps, wrapper, monitor_kwargs
    )
    fns = [factory] * n_envs
    if vec_env == "subproc":
        venv: VecEnv = SubprocVecEnv(fns, start_method="forkserver")
    elif vec_env == "dummy":
        venv = LeanDummyVecEnv(fns)
    else:
        raise ValueError(f"vec_env must be 'dummy' or 'subproc', got {vec_env!r}")
    venv.seed(seed)
    return venv

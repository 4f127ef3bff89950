"""Record one episode of an agent as a GIF (the env's ``rgb_array`` frames, via imageio)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.fileio import atomic_write_bytes
from agents.policies import Agent

__all__ = ["VideoResult", "record_gif"]


@dataclass(frozen=True)
class VideoResult:
    path: Path
    frames: int
    steps: int
    success: bool
    episode_return: float


def record_gif(
    agent: Agent,
    out: str | Path,
    env_id: str = "mobrob_gym/PathFollow-v0",
    env_kwargs: Mapping[str, Any] | None = None,
    seed: int = 0,
    every: int = 2,
    fps: float | None = None,
    max_steps: int | None = None,
    render_size: int | None = 360,
) -> VideoResult:
    """Run one deterministic episode with ``render_mode="rgb_array"`` and save a GIF.

    Args:
        agent: from :func:`agents.policies.load_agent`.
        out: the GIF path (written atomically).
        env_id, env_kwargs: the env (e.g. ``{"track": "s_curve", "localiser": "mcl"}``).
        seed: the episode's reset seed.
        every: keep one frame in ``every`` control steps [-].
        fps: GIF frame rate [1/s]; default real time (``render_fps / every``).
        max_steps: time limit override [steps].
        render_size: frame side [px] (the env's ``render_size``; None: the env's default).
    """
    if every < 1:
        raise ValueError(f"every must be an integer >= 1 [-], got {every!r}")
    kwargs = dict(env_kwargs or {})
    if render_size is not None:
        kwargs.setdefault("render_size", render_size)
    env = gym.make(
        env_id,
        render_mode="rgb_array",
        max_episode_steps=max_steps,
        disable_env_checker=True,
        **kwargs,
    )
    try:
        policy = agent.policy_for(env)
        obs, _ = env.reset(seed=seed)
        frames = [np.asarray(env.render())]
        state, start = None, np.ones(1, dtype=bool)
        steps, ret, success, done = 0, 0.0, False, False
        while not done:
            action, state = policy.predict(
                obs[None] if not isinstance(obs, dict) else {k: v[None] for k, v in obs.items()},
                state=state,
                episode_start=start,
                deterministic=True,
            )
            start = np.zeros(1, dtype=bool)
            obs, reward, terminated, truncated, info = env.step(action[0])
            steps += 1
            ret += float(reward)
            success = success or bool(info.get("is_success", False))
            done = bool(terminated or truncated)
            if steps % every == 0 or done:
                frames.append(np.asarray(env.render()))
        render_fps = env.metadata.get("render_fps", 20)
    finally:
        env.close()
    import imageio.v3 as iio

    rate = fps if fps is not None else render_fps / every
    data = iio.imwrite(
        "<bytes>", np.stack(frames), extension=".gif", duration=1000.0 / rate, loop=0
    )
    path = atomic_write_bytes(out, data)
    return VideoResult(
        path=path, frames=len(frames), steps=steps, success=success, episode_return=ret
    )

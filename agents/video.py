"""Record one episode of an agent as a GIF or an MP4 (the env's ``rgb_array`` frames).

The file's extension picks the format: ``.gif`` (imageio's pillow plugin) or ``.mp4`` (H.264
through imageio-ffmpeg, whose wheel ships its own ffmpeg binary: ``pip install
imageio-ffmpeg``, in the ``video`` and ``dev`` extras). Any other extension is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.fileio import atomic_write_bytes
from agents.policies import Agent

__all__ = ["VIDEO_FORMATS", "VideoResult", "check_video_path", "encode_video", "record_gif"]

VIDEO_FORMATS = (".gif", ".mp4")


def check_video_path(out: str | Path) -> str:
    """The format of ``out`` (``.gif`` or ``.mp4``); :class:`UsageError` for another, or for
    MP4 without imageio-ffmpeg."""
    from agents.errors import UsageError

    ext = Path(out).suffix.lower()
    if ext not in VIDEO_FORMATS:
        raise UsageError(f"--out {out}: write a .gif or an .mp4 video, got {ext or 'no'} extension")
    if ext == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise UsageError(
                f"--out {out}: MP4 needs imageio-ffmpeg (pip install imageio-ffmpeg, or "
                "mobrob-gym[video]); or write a .gif"
            ) from None
    return ext


def encode_video(frames: np.ndarray, ext: str, fps: float) -> bytes:
    """``frames`` (n, h, w, 3) uint8 as the bytes of a GIF or an MP4 at ``fps`` [1/s]."""
    import imageio.v3 as iio

    if ext == ".gif":
        return iio.imwrite("<bytes>", frames, extension=".gif", duration=1000.0 / fps, loop=0)
    import os
    import tempfile

    import imageio.v2 as iio2

    h, w = frames.shape[1:3]
    frames = frames[:, : h - h % 2, : w - w % 2]  # yuv420p needs even sides
    fd, tmp = tempfile.mkstemp(suffix=".mp4")
    os.close(fd)
    try:
        with iio2.get_writer(
            tmp, format="FFMPEG", fps=fps, codec="libx264", macro_block_size=2, quality=7
        ) as writer:
            for frame in frames:
                writer.append_data(frame)
        return Path(tmp).read_bytes()
    finally:
        os.unlink(tmp)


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
    """Run one deterministic episode with ``render_mode="rgb_array"``; save a GIF or MP4.

    Args:
        agent: from :func:`agents.policies.load_agent`.
        out: the video path, ``.gif`` or ``.mp4`` (written atomically).
        env_id, env_kwargs: the env (e.g. ``{"track": "s_curve", "localiser": "mcl"}``;
            ``{"render": {"follow": True, "zoom": 3.0}}`` for a closer view that follows the
            robot: ``mobrob video --follow --zoom 3``).
        seed: the episode's reset seed.
        every: keep one frame in ``every`` control steps [-].
        fps: frame rate [1/s]; default real time (``render_fps / every``).
        max_steps: time limit override [steps].
        render_size: frame side [px] (the env's ``render_size``; None: the env's default).
    """
    ext = check_video_path(out)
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
    rate = fps if fps is not None else render_fps / every
    data = encode_video(np.stack(frames), ext, rate)
    path = atomic_write_bytes(out, data)
    return VideoResult(
        path=path, frames=len(frames), steps=steps, success=success, episode_return=ret
    )

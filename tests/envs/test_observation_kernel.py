"""envs/observation_kernel.py: the compiled observation is the env's Python one, bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym  # noqa: F401 - registers the env


def _both(env):
    """The observation by the kernel and by the Python (the same state)."""
    base = env.unwrapped
    fixed = base._obs_fixed
    assert fixed is not None
    fast = base._observation()
    base._obs_fixed = None
    try:
        slow = base._observation()
    finally:
        base._obs_fixed = fixed
    return fast, slow


@pytest.mark.parametrize(
    "kwargs",
    [
        {},  # a random track (closed), MCL
        {"track": "line"},  # open: the end vertex and the heading at the end
        {"track": "hairpin", "localiser": "ekf"},
        {"track": "circle", "observation": {"include_scan": True}},
        {"track": "s_curve", "observation": {"mode": "dict"}},
    ],
    ids=repr,
)
def test_the_kernel_builds_the_pythons_observation(kwargs) -> None:
    env = gym.make("mobrob_gym/PathFollow-v0", **kwargs)
    rng = np.random.default_rng(0)
    env.reset(seed=3)
    checked = 0
    for _ in range(150):
        fast, slow = _both(env)
        if isinstance(fast, dict):
            assert fast.keys() == slow.keys()
            for name in fast:
                assert np.array_equal(fast[name], slow[name], equal_nan=True), name
        else:
            assert fast.dtype == slow.dtype == np.float32
            assert np.array_equal(fast, slow, equal_nan=True)
        checked += 1
        _, _, terminated, truncated, _ = env.step(rng.uniform([0.2, -1.0], [1.0, 1.0]))
        if terminated or truncated:
            env.reset()
    assert checked == 150
    env.close()


def test_a_path_with_splines_keeps_the_python() -> None:
    env = gym.make("mobrob_gym/PathFollow-v0", track="slalom")
    obs, _ = env.reset(seed=0)
    assert env.unwrapped._obs_fixed is None
    assert env.observation_space.contains(obs)
    env.close()

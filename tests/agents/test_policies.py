"""The PPO predictor's short deterministic path gives ``model.predict``'s actions bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.policies import PPOAgent


@pytest.fixture(scope="module")
def model_and_stats():
    torch.set_num_threads(1)
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Pendulum-v1")] * 2), clip_obs=2.0)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0,
                policy_kwargs={"net_arch": [16, 16], "activation_fn": torch.nn.Tanh})  # fmt: skip
    model.learn(128)  # trained weights, and VecNormalize statistics that are not 0/1
    with torch.no_grad():  # PPO starts with tiny actions (gain 0.01): make some clip
        model.policy.action_net.weight.mul_(300.0)
    venv.obs_rms.update(np.random.default_rng(1).normal(3.0, 2.0, (500, 3)))
    venv.training = False
    return model, venv


def _observations(n: int, seed: int) -> np.ndarray:
    # wide enough that some are clipped by clip_obs and some actions by the action bounds
    return np.random.default_rng(seed).normal(0.0, 8.0, (n, 3)).astype(np.float32)


@pytest.mark.parametrize("batch", [1, 5])
def test_the_short_path_gives_model_predicts_actions_bit_for_bit(model_and_stats, batch):
    model, venv = model_and_stats
    policy = PPOAgent(model, venv, name="t").policy_for(venv)
    assert policy._fast is not None  # the short path applies to MlpPolicy + Gaussian
    for seed in range(20):
        obs = _observations(batch, seed)
        model.policy.set_training_mode(seed % 2 == 0)  # predict switches to eval mode
        got, state = policy.predict(obs, deterministic=True)
        want, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        assert state is None
        assert got.dtype == want.dtype and got.shape == want.shape == (batch, 1)
        assert np.array_equal(got, want)
        assert not model.policy.training
    clipped = [policy.predict(_observations(50, s), deterministic=True)[0] for s in range(5)]
    assert np.any(np.abs(np.concatenate(clipped)) == 2.0)  # the action bounds were hit


def test_the_short_path_without_statistics_and_the_fallbacks(model_and_stats):
    model, venv = model_and_stats
    bare = PPOAgent(model, None, name="t").policy_for(venv)
    obs = _observations(3, 7)
    assert np.array_equal(bare.predict(obs, deterministic=True)[0],
                          model.predict(obs, deterministic=True)[0])  # fmt: skip
    policy = PPOAgent(model, venv, name="t").policy_for(venv)
    one = obs[0]  # unbatched: model.predict's squeezed shape
    got = policy.predict(one, deterministic=True)[0]
    assert got.shape == (1,)
    assert np.array_equal(got, model.predict(venv.normalize_obs(one), deterministic=True)[0])
    # stochastic actions go through model.predict (same seed, same draw)
    torch.manual_seed(3)
    got = policy.predict(obs, deterministic=False)[0]
    torch.manual_seed(3)
    assert np.array_equal(got, model.predict(venv.normalize_obs(obs), deterministic=False)[0])

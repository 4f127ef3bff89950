"""bench_ppo's ceiling: the null env, the config of an id without a block, the episode length."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from benchmarks.bench_ppo import CONFIG, NullEnv, ceiling, load_config, mean_episode_length


def _real_spaces():
    from agents.vec import make_env

    env = make_env("mobrob_gym/PathFollow-v0", {"track": "random"})
    try:
        return env.observation_space, env.action_space
    finally:
        env.close()


def test_the_null_env_has_the_real_spaces_zero_reward_and_fixed_length_episodes():
    obs_space, act_space = _real_spaces()
    env = NullEnv(obs_space, act_space, episode_length=7)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs in obs_space and info == {}
    for _episode in range(2):
        for t in range(1, 8):
            o, r, terminated, truncated, info = env.step(act_space.sample())
            assert np.array_equal(o, obs) and r == 0.0 and not truncated and info == {}
            assert terminated == (t == 7)
        env.reset()
    with pytest.raises(ValueError, match="episode_length"):
        NullEnv(obs_space, act_space, 0)


def test_an_id_without_a_block_gets_the_first_blocks_hyperparameters():
    v0, note0 = load_config(str(CONFIG), "mobrob_gym/PathFollow-v0")
    assert note0 == "" and v0.env_id == "mobrob_gym/PathFollow-v0"
    v1, note1 = load_config(str(CONFIG), "mobrob_gym/PathFollow-v1")
    if note1:  # the config has no v1 block (yet)
        assert "mobrob_gym/PathFollow-v0" in note1
        assert v1.env_id == "mobrob_gym/PathFollow-v1"
        assert dict(v1.hyperparams) == dict(v0.hyperparams) and v1.n_envs == v0.n_envs


def test_mean_episode_length_reads_the_episode_log(tmp_path):
    assert mean_episode_length(tmp_path, 1000) == 1000.0  # no log: the default
    (tmp_path / "episodes.csv").write_text("timesteps,env,return,length\n5,0,1.0,10\n9,1,2.0,30\n")
    assert mean_episode_length(tmp_path, 1000) == 20.0


def test_the_ceiling_trains_the_configs_ppo_on_the_null_env():
    cfg, _ = load_config(str(CONFIG), "mobrob_gym/PathFollow-v0")
    small = {**dict(cfg.hyperparams), "n_steps": 16, "batch_size": 32, "n_epochs": 1}
    out = ceiling(cfg.replace(n_envs=2, hyperparams=small), 64, 10, 0)
    assert out["e2e"] > 0 and out["cpu"] > 0 and out["episode"] == 10.0
    assert out["rollout"] > 0 and out["update"] > 0

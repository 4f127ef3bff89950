"""ShardedVecEnv: the same steps as DummyVecEnv, the attribute routing, errors, PPO bit for bit."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from agents.errors import UsageError
from agents.ppo_config import load_ppo_config
from agents.sharded_vec import ShardedVecEnv, shard_bounds
from agents.suite import repo_root
from agents.train import train
from agents.vec import make_env, make_vec_env

ENV = "mobrob_gym:mobrob_gym/PathFollow-v0"
TINY = repo_root() / "configs" / "ppo" / "ppo_tiny.yaml"


def _fns(n: int, **kwargs):
    env_kwargs = {"localiser": "odometry", "track": "random", **kwargs}
    return [functools.partial(make_env, ENV, env_kwargs, 40)] * n


def _rollout(venv, steps: int, seed: int = 4):
    rng = np.random.default_rng(0)
    venv.seed(seed)
    out = [venv.reset()]
    rewards, dones, terminal = [], [], []
    for _ in range(steps):
        obs, rew, done, infos = venv.step(rng.uniform(-1, 1, (venv.num_envs, 2)).astype(np.float32))
        out.append(obs)
        rewards.append(rew)
        dones.append(done)
        terminal += [(k, i["terminal_observation"]) for k, i in enumerate(infos) if done[k]]
    return np.array(out), np.array(rewards), np.array(dones), terminal


def test_shard_bounds_split_the_envs_evenly():
    assert shard_bounds(8, 2) == [(0, 5), (5, 8)]  # the main process's, the last, is smaller
    assert shard_bounds(8, 3) == [(0, 3), (3, 6), (6, 8)]
    assert shard_bounds(5, 3) == [(0, 2), (2, 4), (4, 5)]
    assert shard_bounds(3, 3) == [(0, 1), (1, 2), (2, 3)]
    assert shard_bounds(2, 2) == [(0, 1), (1, 2)]
    assert shard_bounds(3, 1) == [(0, 3)]
    for n in range(1, 20):
        for k in range(1, n + 1):
            b = shard_bounds(n, k)
            assert len(b) == k and b[0][0] == 0 and b[-1][1] == n
            assert all(lo < hi for lo, hi in b) and all(
                a[1] == c[0] for a, c in itertools.pairwise(b)
            )
    for bad in (0, 4):
        with pytest.raises(ValueError, match=r"n_workers must be in 1\.\.n_envs"):
            shard_bounds(3, bad)


@pytest.mark.parametrize(("workers", "main_shard"), [(2, True), (3, False)])
def test_steps_equal_dummy_vec_env_bit_for_bit(workers, main_shard):
    """Auto-reset, terminal observations, rewards and dones exactly as DummyVecEnv's (episodes
    of 40 steps, so every env resets in 90 steps)."""
    dummy = DummyVecEnv(_fns(3))
    want = _rollout(dummy, 90)
    dummy.close()
    venv = ShardedVecEnv(_fns(3), workers, main_shard=main_shard)
    try:
        got = _rollout(venv, 90)
        assert venv.n_workers == workers and len(venv.processes) == workers - int(main_shard)
    finally:
        venv.close()
    for a, b in zip(want[:3], got[:3], strict=True):
        assert np.array_equal(a, b)
    assert want[2].sum() >= 6  # there were resets to compare
    assert [k for k, _ in want[3]] == [k for k, _ in got[3]]
    assert all(np.array_equal(a, b) for (_, a), (_, b) in zip(want[3], got[3], strict=True))


def test_attributes_and_methods_reach_the_right_env():
    venv = ShardedVecEnv(_fns(3), 2)
    try:
        venv.set_attr("tag", "b", indices=[1])
        venv.set_attr("tag", "x", indices=[0, 2])
        assert venv.get_attr("tag") == ["x", "b", "x"]
        assert venv.get_attr("tag", indices=[2, 1]) == ["x", "b"]
        assert venv.env_is_wrapped(Monitor) == [True, True, True]
        dt = venv.env_method("get_wrapper_attr", "control_dt", indices=2)
        assert dt == venv.get_attr("control_dt", indices=[2]) and 0.0 < dt[0] < 1.0
        assert venv.has_attr("control_dt") and not venv.has_attr("no_such_attribute")
        with pytest.raises(AttributeError):
            venv.get_attr("no_such_attribute", indices=[1])
        venv.reset()  # still serving after an error
    finally:
        venv.close()
    venv.close()  # twice is fine


def test_a_bad_env_config_raises_in_the_main_process():
    with pytest.raises(ValueError, match="localiser"):
        ShardedVecEnv(_fns(2, localiser="no_such_localiser"), 2, main_shard=False)


def test_make_vec_env_and_the_config_check_the_worker_count():
    with pytest.raises(ValueError, match="workers is for vec_env='sharded'"):
        make_vec_env(ENV, 2, {}, 0, vec_env="dummy", workers=2)
    cfg = load_ppo_config(TINY)
    with pytest.raises(UsageError, match="vec_workers"):
        cfg.replace(vec_env="dummy", vec_workers=2)
    with pytest.raises(UsageError, match="at most n_envs"):
        cfg.replace(vec_env="sharded", vec_workers=3)


@pytest.mark.slow
def test_ppo_trains_bit_for_bit_as_with_dummy_vec_env(tmp_path):
    """The training result does not depend on the vec env: same parameters to the last bit."""
    import torch
    from stable_baselines3 import PPO

    cfg = load_ppo_config(TINY).replace(
        n_timesteps=256, eval_freq=0, eval_suite=None, checkpoint_freq=0
    )
    params = []
    for name, vec in (("dummy", {"vec_env": "dummy"}), ("sharded", {"vec_env": "sharded"})):
        train(cfg.replace(**vec, vec_workers=2 if name == "sharded" else None), tmp_path / name)
        params.append(PPO.load(tmp_path / name / "model.zip", device="cpu").policy.state_dict())
    assert params[0].keys() == params[1].keys()
    assert all(torch.equal(params[0][k], params[1][k]) for k in params[0])


@pytest.mark.parametrize("bad_env", [0, 2])  # in the worker's shard, in the main process's
def test_an_env_error_is_raised_and_leaves_the_vec_env_usable(bad_env):
    venv = ShardedVecEnv(_fns(3), 2)  # shards [0, 2) in a worker, [2, 3) here
    try:
        venv.reset()
        actions = np.zeros((3, 2), dtype=np.float32)
        actions[bad_env] = np.nan
        with pytest.raises(ValueError, match="finite"):
            venv.step(actions)
        assert not venv.waiting
        obs, *_ = venv.step(np.zeros((3, 2), dtype=np.float32))  # no stale replies left
        assert obs.shape == (3, venv.observation_space.shape[0])
        # non-adjacent indexes of one shard: every reply in its place
        venv.set_attr("tag", "main", indices=[2])
        venv.set_attr("tag", "worker", indices=[0, 1])
        assert venv.get_attr("tag", indices=[2, 0, 2, 1]) == ["main", "worker", "main", "worker"]
    finally:
        venv.close()


def test_close_copes_with_a_dead_worker():
    venv = ShardedVecEnv(_fns(2), 2)
    venv.processes[0].kill()
    venv.processes[0].join()
    with pytest.raises(RuntimeError, match="worker died"):
        venv.reset()
    venv.close()  # returns, closing the main shard's env too
    assert venv.closed

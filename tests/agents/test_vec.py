"""LeanDummyVecEnv steps the envs as SB3's DummyVecEnv does: the same PPO run to the last bit."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.vec import LeanDummyVecEnv, make_env, make_vec_env

ENV = "mobrob_gym/PathFollow-v0"
KWARGS = {"track": "random", "localiser": "mcl"}


def _factories(n: int, max_steps: int):
    # a short TimeLimit so that truncations (and their terminal observations) happen too
    return [lambda: make_env(ENV, KWARGS, max_episode_steps=max_steps)] * n


def test_make_vec_env_dummy_is_the_lean_one():
    venv = make_vec_env(ENV, 2, KWARGS, 0)
    try:
        assert type(venv) is LeanDummyVecEnv
        assert isinstance(venv, DummyVecEnv)
    finally:
        venv.close()


def test_steps_resets_and_infos_are_dummy_vec_envs():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (120, 3, 2)).astype(np.float32)
    out = []
    for cls in (DummyVecEnv, LeanDummyVecEnv):
        venv = cls(_factories(3, 40))
        venv.seed(5)
        obs = [venv.reset()]
        steps = []
        for a in actions:
            o, r, d, infos = venv.step(a)
            steps.append((o, r, d, infos))
        venv.close()
        out.append((obs, steps))
    (obs_a, steps_a), (obs_b, steps_b) = out
    assert np.array_equal(obs_a[0], obs_b[0])
    ends = 0
    for (oa, ra, da, ia), (ob, rb, db, ib) in zip(steps_a, steps_b, strict=True):
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb) and np.array_equal(da, db)
        ends += int(da.sum())
        for i in np.flatnonzero(db):  # the last observation, not the reset's that replaced it
            assert not np.array_equal(ib[i]["terminal_observation"], ob[i])
        for x, y in zip(ia, ib, strict=True):
            assert x.keys() == y.keys()
            for key in x:
                if isinstance(x[key], np.ndarray):
                    assert np.array_equal(x[key], y[key])
                elif key == "episode":  # the Monitor's return and length ("t": wall time)
                    assert (x[key]["r"], x[key]["l"]) == (y[key]["r"], y[key]["l"])
                else:
                    assert x[key] == y[key], key
    assert ends >= 3  # episodes ended (truncated at 40 steps at the latest) and were reset
    # each step's infos are new dicts: a later step does not change an earlier one's
    first = steps_b[0][3][0]
    assert "terminal_observation" not in first and first is not steps_b[1][3][0]


@pytest.mark.slow
def test_a_ppo_run_is_the_same_to_the_last_bit():
    torch.set_num_threads(1)
    params = []
    for cls in (DummyVecEnv, LeanDummyVecEnv):
        venv = cls(_factories(2, 60))
        venv.seed(0)
        venv = VecNormalize(venv)
        model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=2, seed=0,
                    policy_kwargs={"net_arch": [16, 16]})  # fmt: skip
        model.learn(256)
        params.append([p.detach().clone() for p in model.policy.parameters()])
        params[-1].append(torch.as_tensor(venv.obs_rms.mean))
        venv.close()
    assert all(torch.equal(a, b) for a, b in zip(*params, strict=True))

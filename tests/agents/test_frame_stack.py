"""Frame stacking carried by the model: the evaluation path stacks the bare env's
observations exactly as VecFrameStack did in training, and the belief ablation zeroes the
fields in every stacked frame."""

from __future__ import annotations

import pickle
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import VecFrameStack
from v1_helpers import tiny

import mobrob_gym
from agents.belief_ablation import BELIEF_FIELDS, ZeroFieldsExtractor, zeroing_policy_kwargs
from agents.errors import UsageError
from agents.policies import (
    FRAME_STACK_ATTR,
    FrameStackPolicy,
    PPOAgent,
    frame_stack_of,
    load_agent,
)
from agents.ppo_config import build_ppo_kwargs, load_ppo_config
from agents.suite import repo_root
from agents.vec import make_env, make_vec_env

STACK = repo_root() / "configs" / "ppo" / "ppo_differential_stack-v1.yaml"
SCRATCH = repo_root() / "configs" / "ppo" / "ppo_differential_scratch-v1.yaml"
N_STACK = 3
SHORT = 15  # [steps] the episode limit of the comparison: two episode boundaries in 40 steps


@pytest.fixture(scope="module", params=[None, {"forward_only": True}], ids=["bare", "safety"])
def stacked_run(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    """A tiny v1 run with frame_stack 3 and the in-training validation (eval_freq > 0),
    without the safety stop and with the study's (forward speeds only)."""
    from agents.train import train

    cfg = tiny(load_ppo_config(SCRATCH), frame_stack=N_STACK, safety_stop=request.param)
    assert cfg.eval_freq > 0  # the training's own validation goes through PPOAgent
    run = tmp_path_factory.mktemp("stack") / "run"
    train(cfg, run, overwrite=True)
    return cfg, run


def test_the_stack_config_is_the_scratch_config_with_frame_stack_4() -> None:
    stack, scratch = load_ppo_config(STACK), load_ppo_config(SCRATCH)
    assert stack.frame_stack == 4 and scratch.frame_stack is None
    assert stack == scratch.replace(frame_stack=4)  # nothing else changed


def test_a_stacked_model_carries_the_stack_and_validates_during_training(stacked_run) -> None:
    cfg, run = stacked_run
    assert (run / "evaluations.csv").read_text().count("\n") >= 2  # eval_freq ran
    assert (run / "best_model.zip").is_file()
    agent = load_agent(str(run / "model.zip"))
    assert isinstance(agent, PPOAgent) and agent.frame_stack == N_STACK
    assert getattr(agent.model, FRAME_STACK_ATTR) == N_STACK  # from the .zip itself
    n_obs = gym.make(cfg.env_id).observation_space.shape[0]
    assert agent.model.observation_space.shape == (N_STACK * n_obs,)


def test_evaluation_stacks_as_vec_frame_stack_did_in_training(stacked_run) -> None:
    """The agent on the bare env acts as the model on VecNormalize(VecFrameStack(venv)) of
    the same seed (with the safety stop on the raw envs, as training puts it), bit for bit,
    across episode boundaries."""
    from agents.safety_filter import wrap_training_envs

    cfg, run = stacked_run
    agent = load_agent(str(run / "model.zip"))
    seed = 3
    venv = make_vec_env(cfg.env_id, 1, cfg.env_kwargs, seed, max_episode_steps=SHORT)
    safe = None
    if cfg.safety_params() is not None:
        safe = venv = wrap_training_envs(venv, cfg.safety_params(), cfg.env_id, cfg.env_kwargs,
                                         forward=True)  # fmt: skip
    with (run / "vecnormalize.pkl").open("rb") as fh:
        vecnorm = pickle.load(fh)
    vecnorm.set_venv(VecFrameStack(venv, N_STACK))
    vecnorm.training, vecnorm.norm_reward = False, False
    env = make_env(cfg.env_id, cfg.env_kwargs, SHORT)
    policy = agent.policy_for(env)
    assert isinstance(policy if safe is None else policy.inner, FrameStackPolicy)
    vobs = vecnorm.reset()
    obs, _ = env.reset(seed=seed)
    start, boundaries = True, 0
    for _ in range(40):
        raw, _ = agent.model.predict(vobs, deterministic=True)
        expected = raw if safe is None else safe.filter(raw)  # what the env is given
        action, _ = policy.predict(obs[None], episode_start=np.array([start]), deterministic=True)
        assert np.array_equal(action, expected)
        vobs, _, dones, _ = vecnorm.step(raw)
        obs, _, terminated, truncated, _ = env.step(action[0])
        start = bool(terminated or truncated)
        assert start == bool(dones[0])
        if start:
            boundaries += 1
            obs, _ = env.reset()  # DummyVecEnv's auto-reset: no seed, the env's own rng
    assert boundaries >= 2
    vecnorm.close()
    env.close()


def test_the_stack_matters_and_restarts_at_an_episode_start(stacked_run) -> None:
    cfg, run = stacked_run
    agent = load_agent(str(run / "model.zip"))
    env = make_env(cfg.env_id, cfg.env_kwargs, None)
    policy = agent.policy_for(env)
    if cfg.safety_params() is not None:
        policy = policy.inner  # the model's own action, before the stop
    first, _ = env.reset(seed=0)
    a0, _ = policy.predict(first, episode_start=np.array([True]), deterministic=True)
    again, _ = policy.predict(first, episode_start=np.array([True]), deterministic=True)
    assert np.array_equal(a0, again)  # restarted: the same stack [0, 0, first]
    a1, _ = policy.predict(first, episode_start=np.array([False]), deterministic=True)
    assert not np.array_equal(a0, a1)  # [0, first, first]: the history reaches the action
    env.close()


def test_a_model_without_frame_stack_is_unchanged(tiny_run) -> None:
    agent = load_agent(str(tiny_run))
    assert agent.frame_stack is None
    env = gym.make("mobrob_gym/PathFollow-v0")
    assert not isinstance(agent.policy_for(env), FrameStackPolicy)
    env.close()


def test_frame_stack_of_falls_back_to_the_run_config(tmp_path) -> None:
    (tmp_path / "config.yaml").write_text("e/X-v0:\n  frame_stack: 2\nmobrob:\n  seed: 1\n")
    assert frame_stack_of(SimpleNamespace(), tmp_path) == 2  # a model without the attribute
    assert frame_stack_of(SimpleNamespace(**{FRAME_STACK_ATTR: None}), tmp_path) is None
    assert frame_stack_of(SimpleNamespace(), None) is None
    with pytest.raises(UsageError, match="integer >= 1"):
        frame_stack_of(SimpleNamespace(**{FRAME_STACK_ATTR: 0}))


def test_the_ablation_zeroes_the_belief_in_every_frame() -> None:
    cfg = load_ppo_config(STACK).replace(zero_obs_fields=BELIEF_FIELDS)
    kwargs = build_ppo_kwargs(cfg)["policy_kwargs"]
    assert kwargs == zeroing_policy_kwargs(cfg, load_ppo_config(STACK).policy_kwargs)
    base = make_vec_env(cfg.env_id, 2, cfg.env_kwargs, 5)
    venv = VecFrameStack(base, cfg.frame_stack)
    layout = mobrob_gym.describe(base.envs[0]).layout
    frames = [venv.reset()]
    for _ in range(6):  # fill the stack with observations of distinct steps
        frames.append(venv.step(np.zeros((2, 2), dtype=np.float32))[0])
    obs = np.concatenate(frames)
    ext = ZeroFieldsExtractor(venv.observation_space, **kwargs["features_extractor_kwargs"])
    seen = ext(torch.as_tensor(obs)).numpy()
    size = layout.size if hasattr(layout, "size") else base.observation_space.shape[0]
    assert obs.shape[1] == cfg.frame_stack * size
    for k in range(cfg.frame_stack):
        before = layout.decode(obs[:, k * size : (k + 1) * size])
        after = layout.decode(seen[:, k * size : (k + 1) * size])
        for name in layout.names:
            if name in BELIEF_FIELDS:
                assert np.all(after[name] == 0.0), (k, name)
                assert np.any(before[name] != 0.0), (k, name)  # a belief was there
            else:
                assert np.array_equal(after[name], before[name]), (k, name)
    venv.close()


def test_the_study_refuses_an_unknown_variant(tmp_path) -> None:
    from agents.belief_ablation import run_ablation

    with pytest.raises(UsageError, match="variants must be some of full, ablated"):
        run_ablation(STACK, [0], "configs/benchmark/tiny.yaml", tmp_path, variants=("oracle",))

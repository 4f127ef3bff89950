"""The behaviour-cloning start (agents/bc_init.py): the fitted policy acts as its teacher on
the teacher's states, the same seed gives the same policy, a tiny training with the callback
runs and saves, and bad settings fail naming the key."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.bc_init import BehaviourCloningInit, teacher_labels
from agents.errors import UsageError
from agents.ppo_config import build_ppo_kwargs, load_ppo_config
from tests.agents.v1_helpers import V1_CONFIGS, tiny

FORWARD = {"forward_only": True}
SMALL = dict(teacher="pure_pursuit", steps=800, noise=0.2, epochs=20, batch_size=128,
             value_iterations=1)  # fmt: skip


def _model(seed: int = 0, safety: object = FORWARD):
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.train import _build_env

    cfg = tiny(load_ppo_config(V1_CONFIGS["ackermann"]), safety_stop=safety, seed=seed)
    venv = VecNormalize(_build_env(cfg, seed), **cfg.normalize_kwargs())
    model = PPO(cfg.policy, venv, seed=seed, device="cpu", **build_ppo_kwargs(cfg))
    model.set_logger(configure(folder=None, format_strings=[]))
    model._last_obs = venv.reset()  # what model.learn does before on_training_start
    return model


def _mean_and_teacher_on_fresh_states(model, steps: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """The policy's mean action and the teacher's label along the teacher's own (clean)
    drive on the run's envs, from the fresh episodes the callback left."""
    from baselines.registry import make_controller

    venv = model.get_env()
    teacher = make_controller("pure_pursuit", venv, safety={"enabled": False})
    means, labels = [], []
    starts = np.ones(venv.num_envs, dtype=bool)
    for _ in range(steps):
        raw = venv.get_original_obs()
        label = teacher_labels(teacher.predict(raw, episode_start=starts)[0], forward=True)
        obs = torch.as_tensor(venv.normalize_obs(raw.astype(np.float32)))
        with torch.no_grad():
            mean = model.policy.get_distribution(obs).distribution.mean.numpy()
        means.append(mean)
        labels.append(label)
        _, _, done, _ = venv.step(label.astype(np.float32))
        starts = np.asarray(done, dtype=bool)
    return np.concatenate(means), np.concatenate(labels)


def test_the_fitted_policy_acts_as_its_teacher_and_the_seed_fixes_it() -> None:
    torch.set_num_threads(1)
    model = _model()
    cb = BehaviourCloningInit(**SMALL)
    cb.init_callback(model)
    cb.on_training_start({}, {})
    assert cb.summary["env_steps"] == 800 and cb.summary["actor_mse"] < 0.05
    assert np.isfinite(cb.summary["value_mse"])
    assert model.policy.log_std.detach().numpy() == pytest.approx(np.log(0.2))
    mean, labels = _mean_and_teacher_on_fresh_states(model)
    mse = float(np.mean((mean - labels) ** 2))
    assert np.abs(mean[:, 0] - labels[:, 0]).mean() < 0.2  # the speed, in PPO's units
    # the same seed: the same policy, bit for bit
    again = _model()
    cb2 = BehaviourCloningInit(**SMALL)
    cb2.init_callback(again)
    cb2.on_training_start({}, {})
    for a, b in zip(model.policy.parameters(), again.policy.parameters(), strict=True):
        assert torch.equal(a, b)
    # another seed: first unfitted (its mean is about 0, far from the speed label 2 u - 1),
    # then fitted to another policy
    other = _model(seed=1)
    untrained_mean, untrained_labels = _mean_and_teacher_on_fresh_states(other, 30)
    untrained_mse = float(np.mean((untrained_mean - untrained_labels) ** 2))
    assert untrained_mse > 0.1
    assert mse < 0.25 * untrained_mse, (mse, untrained_mse)
    cb3 = BehaviourCloningInit(**SMALL)
    cb3.init_callback(other)
    cb3.on_training_start({}, {})
    assert not torch.equal(other.policy.action_net.weight, model.policy.action_net.weight)


def test_a_resumed_run_is_not_refitted() -> None:
    model = _model()
    model.num_timesteps = 2048
    weights = model.policy.action_net.weight.detach().clone()
    cb = BehaviourCloningInit(**SMALL)
    cb.init_callback(model)
    cb.on_training_start({}, {})
    assert cb.summary == {} and torch.equal(model.policy.action_net.weight, weights)


def test_labels_invert_the_forward_only_mapping() -> None:
    from agents.safety_filter import map_actions

    teacher = np.array([[0.8, 0.3], [0.0, -1.0], [-0.4, 0.5], [1.0, 0.0]])
    labels = teacher_labels(teacher, forward=True)
    assert labels[:, 0].tolist() == pytest.approx([0.6, -1.0, -1.0, 1.0])
    assert labels[:, 1].tolist() == teacher[:, 1].tolist()
    # the filter maps the label back onto the teacher's forward speed (a reverse one: 0)
    assert map_actions(labels, True)[:, 0].tolist() == pytest.approx([0.8, 0.0, 0.0, 1.0])
    assert teacher_labels(teacher, forward=False).tolist() == teacher.tolist()


def test_tiny_training_with_the_callback_runs_and_saves(tmp_path) -> None:
    from agents.train import train

    # one DAgger round too: the fitted student drives, the teacher labels
    bc = {**SMALL, "steps": 200, "epochs": 2, "dagger_rounds": 1}
    entry = {"agents.bc_init.BehaviourCloningInit": bc}
    cfg = tiny(load_ppo_config(V1_CONFIGS["ackermann"]), safety_stop=FORWARD, callback=[entry])
    result = train(cfg, tmp_path / "run")
    run = tmp_path / "run"
    assert result.num_timesteps >= 256
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "progress.csv"):
        assert (run / name).is_file(), name
    assert "BehaviourCloningInit" in (run / "config.yaml").read_text()
    header = (run / "progress.csv").read_text().splitlines()[0]
    assert "bc/actor_mse" in header and "bc/env_steps" in header
    assert "bc/success_round1" in header  # the DAgger round ran


def test_bad_settings_name_the_key() -> None:
    hint = r"teacher: unknown baseline 'pure_persuit'; did you mean 'pure_pursuit'"
    with pytest.raises(UsageError, match=hint):
        BehaviourCloningInit(teacher="pure_persuit")
    with pytest.raises(UsageError, match=r"noise must be in \[0.0, 2.0\] \[-\], got -0.1"):
        BehaviourCloningInit(noise=-0.1)
    with pytest.raises(UsageError, match="steps must be an integer >= 1, got 0"):
        BehaviourCloningInit(steps=0)
    with pytest.raises(UsageError, match="log_std must be given when noise is 0"):
        BehaviourCloningInit(noise=0.0)
    # an unknown key in the config's callback entry: the config names it
    entry = {"agents.bc_init.BehaviourCloningInit": {"teacher": "stanley", "stepz": 10}}
    with pytest.raises(UsageError, match=r"BehaviourCloningInit.*unexpected keyword.*'stepz'"):
        load_ppo_config(V1_CONFIGS["ackermann"]).replace(callback=[entry])
    # a teacher that cannot drive the vehicle: named when the run starts
    cb = BehaviourCloningInit(teacher="stop_turn_go", steps=10)
    cb.init_callback(_model())
    with pytest.raises(UsageError, match="teacher 'stop_turn_go'"):
        cb.on_training_start({}, {})

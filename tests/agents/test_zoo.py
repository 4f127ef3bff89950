"""The zoo format both ways: rl_zoo3 trains the project's files, `mobrob train` reads the zoo's."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys

import pytest
import torch.nn
import yaml
from stable_baselines3 import PPO

from agents.cli import main
from agents.errors import UsageError
from agents.ppo_config import load_ppo_config, ppo_config_to_yaml
from agents.suite import repo_root
from agents.zoo_syntax import parse_zoo_expr, zoo_expr

REPO = repo_root()
TINY = REPO / "configs" / "ppo" / "ppo_tiny.yaml"
DEFAULT = REPO / "configs" / "ppo" / "ppo_default.yaml"
SUITE = REPO / "configs" / "benchmark" / "tiny_v0.yaml"  # ppo_tiny.yaml trains on v0
ENV = "mobrob_gym/PathFollow-v0"

pytest.importorskip("rl_zoo3")


def _zoo_preprocess(config_path, env_id):
    """The zoo's own reading of a file: read_hyperparameters + _preprocess_hyperparams."""
    import argparse

    from rl_zoo3.exp_manager import ExperimentManager

    import mobrob_gym  # noqa: F401  (what --gym-packages mobrob_gym does)

    manager = ExperimentManager(
        argparse.Namespace(), "ppo", env_id, "/tmp/unused", config=str(config_path)
    )
    hyper, _saved = manager.read_hyperparameters()
    hyper, *_wrappers_callbacks = manager._preprocess_hyperparams(hyper)
    return manager, hyper


@pytest.mark.parametrize("env_id", [ENV, "mobrob_gym/PathFollowAckermann-v0"])
def test_the_zoo_reads_every_project_block_into_ppo_arguments(env_id):
    manager, hyper = _zoo_preprocess(DEFAULT, env_id)
    ppo_args = set(inspect.signature(PPO.__init__).parameters)
    assert set(hyper) <= ppo_args, set(hyper) - ppo_args  # nothing PPO would reject
    assert "seed" not in hyper and "eval_freq" not in hyper
    assert hyper["policy_kwargs"]["activation_fn"] is torch.nn.Tanh
    assert manager.normalize and manager.normalize_kwargs["norm_reward"] is True
    ours = load_ppo_config(DEFAULT, env_id)
    assert manager.n_timesteps == ours.n_timesteps and manager.n_envs == ours.n_envs
    assert dict(hyper["policy_kwargs"]) == dict(ours.policy_kwargs)  # both read the same


@pytest.mark.slow
def test_rl_zoo3_trains_ppo_tiny_as_it_is_and_mobrob_eval_runs_its_model(tmp_path):
    logs = tmp_path / "logs"
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", ENV,
           "--gym-packages", "mobrob_gym", "-conf", str(TINY), "-n", "256", "-f", str(logs),
           "--eval-freq", "-1", "--seed", "1"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(REPO), "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    run = logs / "ppo" / "mobrob_gym-PathFollow-v0_1"
    model = run / "mobrob_gym-PathFollow-v0.zip"
    assert model.is_file() and (run / "mobrob_gym-PathFollow-v0" / "vecnormalize.pkl").is_file()
    assert PPO.load(model, device="cpu").num_timesteps >= 256
    out = tmp_path / "zoo.json"
    assert main(["eval", "--agent", str(model), "--suite", str(SUITE), "--json", str(out)]) == 0
    assert out.is_file()


GENUINE = """\
mobrob_gym/PathFollow-v0:
  n_envs: 1
  n_timesteps: !!float 128
  policy: 'MlpPolicy'
  n_steps: 64
  batch_size: 32
  n_epochs: 1
  learning_rate: !!float 3e-4
  clip_range: lin_0.2
  policy_kwargs: "dict(net_arch=dict(pi=[16], vf=[16]), activation_fn=nn.ReLU, ortho_init=False)"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  frame_stack: 2
  env_wrapper:
    - gymnasium.wrappers.RecordEpisodeStatistics:
        buffer_length: 10
        stats_key: wrapper_episode  # the Monitor writes info["episode"]
  callback:
    - stable_baselines3.common.callbacks.CheckpointCallback:
        save_freq: 64
        save_path: {ckpt}
  env_kwargs:
    track: random
    episode: {{time_limit: 2.0}}
"""


def test_mobrob_train_reads_a_genuine_zoo_file(tmp_path):
    path = tmp_path / "zoo.yml"
    path.write_text(GENUINE.format(ckpt=tmp_path / "zoo_ckpt"))
    cfg = load_ppo_config(path)
    assert cfg.n_timesteps == 128 and isinstance(cfg.n_timesteps, int)
    assert cfg.normalize == {"norm_obs": True, "norm_reward": False}
    assert cfg.policy_kwargs["activation_fn"] is torch.nn.ReLU
    assert cfg.monitor_kwargs == {"info_keywords": ("is_success",)}
    import gymnasium as gym

    wrapped = cfg.env_wrappers()(gym.make(ENV))
    assert isinstance(wrapped, gym.wrappers.RecordEpisodeStatistics)
    assert wrapped.return_queue.maxlen == 10
    rc = main(["train", "--config", str(path), "--runs-dir", str(tmp_path / "runs"),
               "--name", "zoo", "--no-progress-bar"])  # fmt: skip
    assert rc == 0
    run = tmp_path / "runs" / "zoo"
    model = PPO.load(run / "model.zip", device="cpu")
    n_obs = gym.make(ENV).observation_space.shape[0]
    assert model.observation_space.shape == (2 * n_obs,)  # frame_stack: 2
    assert model.policy.mlp_extractor.policy_net[1].__class__ is torch.nn.ReLU
    assert list((tmp_path / "zoo_ckpt").glob("rl_model_*_steps.zip"))  # the callback ran
    with (run / "vecnormalize.pkl").open("rb") as fh:
        import pickle

        vn = pickle.load(fh)
    assert vn.norm_obs and not vn.norm_reward
    assert load_ppo_config(run / "config.yaml") == cfg  # the resolved file reads back


def test_the_resolved_config_is_a_zoo_file_too(tmp_path):
    cfg = load_ppo_config(DEFAULT, "mobrob_gym/PathFollowAckermann-v0").replace(seed=3)
    path = tmp_path / "resolved.yaml"
    path.write_text(ppo_config_to_yaml(cfg))
    assert load_ppo_config(path) == cfg
    _, hyper = _zoo_preprocess(path, cfg.env_id)
    assert hyper["policy_kwargs"]["log_std_init"] == -0.5


def test_project_keys_in_a_zoo_block_say_where_they_go(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(f"{ENV}:\n  n_timesteps: 100\n  eval_freq: 10\n")
    with pytest.raises(UsageError, match="move it to the top-level 'mobrob' section"):
        load_ppo_config(path)
    path.write_text(f"{ENV}:\n  n_timesteps: 100\nmobrob:\n  evalfreq: 10\n")
    with pytest.raises(UsageError, match="did you mean 'eval_freq'"):
        load_ppo_config(path)


def test_mobrob_section_per_id_overrides_and_the_default_block(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "default": {"n_timesteps": 100},
                ENV: {"n_timesteps": 200},
                "mobrob": {"seed": 4, ENV: {"seed": 9}},
            }
        )
    )
    assert load_ppo_config(path, ENV).seed == 9
    other = load_ppo_config(path, "mobrob_gym/PathFollowAckermann-v0")  # the zoo's fallback
    assert other.n_timesteps == 100 and other.seed == 4


def test_frame_stack_goes_with_the_held_out_evaluation_a_vec_wrapper_does_not(tmp_path):
    path = tmp_path / "c.yaml"
    own = "mobrob:\n  eval_suite: configs/benchmark/tiny.yaml\n  eval_freq: 50\n"
    path.write_text(f"{ENV}:\n  n_timesteps: 100\n  frame_stack: 2\n" + own)
    assert load_ppo_config(path).frame_stack == 2  # the model carries the stacking
    path.write_text(
        f"{ENV}:\n  n_timesteps: 100\n"
        "  vec_env_wrapper: stable_baselines3.common.vec_env.VecCheckNan\n" + own
    )
    with pytest.raises(UsageError, match="vec_env_wrapper"):
        load_ppo_config(path)


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "dict(a=os.system)",
        "nn.Module.__subclasses__()",
        "(lambda: 1)()",
        "dict(a=1 + 2)",
        "[x for x in range(3)]",
        "open('/etc/passwd')",
        "torch.load",
        "nn.functional",
    ],
)
def test_zoo_strings_are_parsed_never_evaluated(text):
    with pytest.raises(UsageError):
        parse_zoo_expr(text, "policy_kwargs")


def test_zoo_strings_parse_to_values_and_back():
    value = parse_zoo_expr(
        "dict(net_arch=dict(pi=[64, 64], vf=[32]), activation_fn=nn.Tanh, "
        "optimizer_class=th.optim.Adam, optimizer_kwargs=dict(eps=1e-5), log_std_init=-1, "
        "info_keywords=('is_success',))"
    )
    assert value == {
        "net_arch": {"pi": [64, 64], "vf": [32]},
        "activation_fn": torch.nn.Tanh,
        "optimizer_class": torch.optim.Adam,
        "optimizer_kwargs": {"eps": 1e-5},
        "log_std_init": -1,
        "info_keywords": ("is_success",),
    }
    assert parse_zoo_expr(zoo_expr(value)) == value
    assert parse_zoo_expr("torch.nn.ReLU") is torch.nn.ReLU

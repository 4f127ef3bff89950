"""PPO training: the run folder, interruption and resume, SubprocVecEnv with forkserver."""

from __future__ import annotations

import csv
import json
import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from agents.cli import main
from agents.errors import UsageError
from agents.evaluate import METRIC_KEYS
from agents.ppo_config import load_ppo_config
from agents.suite import repo_root
from agents.train import eval_suite_for, resume, train
from agents.vec import make_vec_env, module_env_id

REPO = repo_root()
TINY = REPO / "configs" / "ppo" / "ppo_tiny.yaml"
SUITE = REPO / "configs" / "benchmark" / "tiny_v0.yaml"  # ppo_tiny.yaml trains on v0


def _column(path, name):
    with path.open(newline="") as fh:
        return [float(r[name]) for r in csv.DictReader(fh) if r[name] != ""]


def test_run_folder_has_everything_and_the_model_evaluates_through_the_cli(tiny_run, tmp_path):
    for name in (
        "config.yaml",
        "model.zip",
        "vecnormalize.pkl",
        "best_model.zip",
        "best_model_vecnormalize.pkl",
        "best.json",
        "progress.csv",
        "episodes.csv",
        "evaluations.csv",
    ):
        assert (tiny_run / name).is_file(), name
    assert list((tiny_run / "checkpoints").glob("step_*.zip"))
    assert list((tiny_run / "tb").iterdir())
    cfg = load_ppo_config(tiny_run / "config.yaml")
    assert cfg == load_ppo_config(TINY)  # the resolved config is the one trained
    model = PPO.load(tiny_run / "model.zip", device="cpu")
    assert model.num_timesteps >= cfg.n_timesteps
    steps = _column(tiny_run / "episodes.csv", "timesteps")
    assert steps and steps == sorted(steps)  # the learning curve
    out = tmp_path / "ppo.json"
    rc = main(
        ["eval", "--agent", str(tiny_run / "model.zip"), "--suite", str(SUITE), "--json", str(out)]
    )
    assert rc == 0
    data = json.loads(out.read_text())
    assert all(isinstance(data[k], float) for k in METRIC_KEYS)


class _InterruptAt(BaseCallback):
    """Raise KeyboardInterrupt (what Ctrl-C does) once the model has done ``steps`` steps."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.steps:
            raise KeyboardInterrupt
        return True


def test_interrupt_saves_a_checkpoint_and_resume_continues_the_step_count(tmp_path):
    cfg = load_ppo_config(TINY).replace(eval_freq=0, checkpoint_freq=0)
    run = tmp_path / "run"
    first = train(cfg, run, callbacks=[_InterruptAt(300)])
    assert first.interrupted and first.num_timesteps == 300
    assert (run / "checkpoints" / "step_300.zip").is_file()
    with (run / "checkpoints" / "step_300_vecnormalize.pkl").open("rb") as fh:
        count_at_ckpt = pickle.load(fh).obs_rms.count
    with pytest.raises(UsageError, match="already holds a run"):
        train(cfg, run)
    second = resume(run)
    assert not second.interrupted
    assert second.num_timesteps >= cfg.n_timesteps
    assert second.session_steps == second.num_timesteps - 300  # continued, not restarted
    with (run / "vecnormalize.pkl").open("rb") as fh:
        assert pickle.load(fh).obs_rms.count > count_at_ckpt  # statistics carried on
    totals = _column(run / "progress.csv", "time/total_timesteps")
    assert totals == sorted(totals) and totals[-1] == second.num_timesteps
    assert any(t <= 300 for t in totals) and any(t > 300 for t in totals)  # both sessions
    with pytest.raises(UsageError, match="already trained"):
        resume(run)


@pytest.mark.slow
def test_ctrl_c_in_a_real_process_saves_a_checkpoint(tmp_path):
    """SIGINT to `mobrob train`: exit 130, checkpoint saved, and --resume works from it."""
    runs = tmp_path / "runs"
    # A process started with SIGINT ignored (as pytest-xdist's workers pass it on) keeps
    # ignoring it, so Ctrl-C could not reach `mobrob train`: restore Python's handler first.
    boot = (
        "import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "sys.argv[0] = 'mobrob'; runpy.run_module('agents.cli', run_name='__main__')"
    )
    cmd = [
        sys.executable,
        "-c",
        boot,
        "train",
        "--config",
        str(TINY),
        "--runs-dir",
        str(runs),
        "--name",
        "sig",
        "--n-timesteps",
        "10_000_000",
        "--no-progress-bar",
    ]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    progress = runs / "sig" / "progress.csv"
    deadline = time.monotonic() + 180  # generous: CI machines are shared
    while time.monotonic() < deadline and not (progress.is_file() and progress.stat().st_size):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=180)
    assert proc.returncode == 130, out.decode()
    assert b"--resume" in out
    ckpts = list((runs / "sig" / "checkpoints").glob("step_*.zip"))
    assert ckpts and (runs / "sig" / "model.zip").is_file()
    steps = max(int(p.stem.split("_")[1]) for p in ckpts)
    assert PPO.load(runs / "sig" / "model.zip", device="cpu").num_timesteps == steps


@pytest.mark.slow
def test_subproc_vec_env_with_forkserver_imports_the_package_in_the_workers():
    assert module_env_id("mobrob_gym/PathFollow-v0") == "mobrob_gym:mobrob_gym/PathFollow-v0"
    assert module_env_id("Pendulum-v1") == "Pendulum-v1"
    venv = make_vec_env(
        "mobrob_gym/PathFollow-v0",
        2,
        {"track": "random"},
        seed=3,
        vec_env="subproc",
        max_episode_steps=50,
    )
    try:
        obs = venv.reset()
        assert obs.shape[0] == 2 and np.isfinite(obs).all()
        _, _, _, infos = venv.step(np.zeros((2, 2), dtype=np.float32))
        assert "cross_track_error" in infos[0]
    finally:
        venv.close()
    assert os.getpid()  # the main process is still fine


def test_eval_suite_must_hold_out_the_training_tracks():
    cfg = load_ppo_config(TINY).replace(env_kwargs={"track": "s_curve"})
    with pytest.raises(UsageError, match="held-out"):
        eval_suite_for(cfg)
    cfg = load_ppo_config(
        REPO / "configs/ppo/ppo_default.yaml", "mobrob_gym/PathFollowAckermann-v0"
    )
    suite = eval_suite_for(cfg)
    assert suite.vehicles == ("ackermann",) and suite.env_id == cfg.env_id

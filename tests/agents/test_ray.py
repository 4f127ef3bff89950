"""Ray: evaluation fan-out equals the serial run, the sweeps (tiny PPO, a crashing trial, the
best YAML trains) and multi-seed training. One local Ray (2 CPUs) for the module, shut down
after it; the module runs on one xdist worker (``xdist_group`` with ``--dist loadgroup``)."""

from __future__ import annotations

import csv
import json
import shutil
import tempfile
from pathlib import Path

import pytest

from agents.cli import main
from agents.evaluate import evaluate
from agents.policies import load_agent
from agents.suite import load_suite, repo_root

pytestmark = pytest.mark.xdist_group("ray")
ray = pytest.importorskip("ray")

REPO = repo_root()
TINY_SUITE = REPO / "configs" / "benchmark" / "tiny.yaml"
TINY_SUITE_V0 = REPO / "configs" / "benchmark" / "tiny_v0.yaml"  # the tiny run is v0


@pytest.fixture(scope="module")
def local_ray():
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray puts sockets there
    ray.init(num_cpus=2, include_dashboard=False, _temp_dir=temp, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()
        shutil.rmtree(temp, ignore_errors=True)


def _without_time(d: dict) -> dict:
    d = dict(d)
    d.pop("wall_time")
    return d


def test_ray_metrics_equal_the_serial_ones(local_ray):
    from agents.ray_eval import ray_runner

    suite = load_suite(TINY_SUITE).replace(episodes=3, tracks=["s_curve", "hairpin"])
    agent = load_agent("pid")
    serial = evaluate(agent, suite, record="first")
    fanned = evaluate(agent, suite, record="first", runner=ray_runner)
    assert _without_time(fanned.to_dict()) == _without_time(serial.to_dict())
    assert len(fanned.episodes) == 6 and len(fanned.trajectories) == 2
    for a, b in zip(serial.trajectories, fanned.trajectories, strict=True):
        assert (a.cell, a.seed) == (b.cell, b.seed)
        assert (a.true_pose == b.true_pose).all()


def test_eval_cli_with_ray_writes_the_serial_json(local_ray, tmp_path, tiny_run):
    out = {}
    for flag in ([], ["--ray"]):
        path = tmp_path / f"m{len(flag)}.json"
        rc = main(["eval", "--agent", str(tiny_run), "--suite", str(TINY_SUITE_V0),
                   "--json", str(path), *flag])  # fmt: skip
        assert rc == 0
        out[len(flag)] = _without_time(json.loads(path.read_text()))
    assert out[0] == out[1]


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.slow
def test_tiny_sweep_writes_its_csv_and_a_best_yaml_that_trains(local_ray, tmp_path, capsys):
    out = tmp_path / "sweep"
    rc = main(["sweep", "--config", str(REPO / "configs/sweep/tiny.yaml"), "--out", str(out)])
    assert rc == 0
    rows = _rows(out / "trials.csv")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    for r in rows:
        assert float(r["reports"]) >= 1 and r["param/learning_rate"]
        assert (Path(r["run_dir"]) / "config.yaml").is_file()
    best = out / "best.yaml"
    text = best.read_text()
    top = max(rows, key=lambda r: float(r["score"]))
    assert top["trial_id"] in text and "w_cross_track" in text
    rc = main(["train", "--config", str(best), "--runs-dir", str(tmp_path / "runs"),
               "--name", "best", "--n-timesteps", "128", "--no-progress-bar"])  # fmt: skip
    assert rc == 0
    assert (tmp_path / "runs" / "best" / "model.zip").is_file()


def test_a_trial_that_raises_is_reported_and_the_sweep_completes(local_ray, tmp_path, capsys):
    sweep = tmp_path / "crash.yaml"
    sweep.write_text(
        "kind: baseline\ncontroller: pid\nvehicles: [differential]\n"
        f"suite: {TINY_SUITE}\n"
        "space: {lookahead: {grid: [-1.0, 0.8]}}\n"
        "search: {algorithm: grid, num_samples: 1}\nscheduler: {kind: fifo}\n"
    )
    out = tmp_path / "out"
    rc = main(["sweep", "--config", str(sweep), "--out", str(out)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "1 of 2 trials finished" in printed and "failed" in printed
    rows = {float(r["param/lookahead"]): r for r in _rows(out / "trials.csv")}
    assert rows[-1.0]["status"] == "error" and "lookahead" in rows[-1.0]["error"]
    assert rows[0.8]["status"] == "ok" and float(rows[0.8]["episodes"]) == 2
    best = (out / "best_differential.yaml").read_text()
    assert "lookahead: 0.8" in best and "stanley:" in best  # the vehicle's other sections kept


def test_a_sweep_folder_is_not_overwritten_by_accident(local_ray, tmp_path, capsys):
    out = tmp_path / "out"
    (out / "tune_differential").mkdir(parents=True)
    sweep = tmp_path / "s.yaml"
    sweep.write_text("kind: baseline\ncontroller: pid\nspace: {kp: {uniform: [1.0, 2.0]}}\n")
    assert main(["sweep", "--config", str(sweep), "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err


@pytest.mark.slow
def test_seeds_train_as_ray_tasks_and_summarise_their_spread(local_ray, tmp_path, capsys):
    cfg = tmp_path / "ppo.yaml"
    cfg.write_text(
        "mobrob_gym/PathFollow-v0:\n  n_envs: 1\n  n_timesteps: 64\n  n_steps: 32\n"
        "  batch_size: 32\n  n_epochs: 1\n"
        "  env_kwargs: {localiser: odometry, track: random}\n"
        "mobrob:\n  max_episode_steps: 30\n"
        f"  eval_suite: {REPO / 'configs/benchmark/validation.yaml'}\n  eval_episodes: 1\n"
    )
    rc = main(["train", "--config", str(cfg), "--seeds", "0", "1", "--ray",
               "--runs-dir", str(tmp_path), "--name", "ms"])  # fmt: skip
    assert rc == 0
    summary = json.loads((tmp_path / "ms_seeds.json").read_text())
    assert [r["seed"] for r in summary["seeds"]] == [0, 1]
    assert all((tmp_path / f"ms_s{s}" / "model.zip").is_file() for s in (0, 1))
    values = [r["mean_return"] for r in summary["seeds"]]
    assert summary["mean"]["mean_return"] == pytest.approx(sum(values) / 2)
    assert "±" in capsys.readouterr().out


@pytest.mark.slow
def test_a_sweep_stopped_by_ctrl_c_resumes_where_it_stopped(local_ray, tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    suite = tmp_path / "suite.yaml"
    suite.write_text(
        TINY_SUITE.read_text().replace("max_episode_steps: 60", "max_episode_steps: 300")
    )
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"kind: baseline\ncontroller: pid\nsuite: {suite}\n"
        "space: {lookahead: {grid: [0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75]}}\n"
        "search: {algorithm: grid, num_samples: 1, max_concurrent: 1}\nscheduler: {kind: fifo}\n"
    )
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "agents.cli", "sweep", "--config", str(sweep), "--out", str(out),
         "--ray-cpus", "1"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 240
    while not list(out.glob("trials/*/metrics.json")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.stdout.read()
        time.sleep(0.5)
    # the trials that had finished a while before the signal: a trial writes metrics.json just
    # before it reports to Tune, so one caught in between is (rightly) run again on resume
    first = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("trials/*/metrics.json")}
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    printed = proc.communicate(timeout=120)[0]
    if proc.returncode == 0:  # every trial had finished before the signal landed
        pytest.skip("the sweep finished before Ctrl-C arrived")
    assert proc.returncode == 130 and "--resume" in printed
    assert len(list(out.glob("trials/*/metrics.json"))) < 8
    assert main(["sweep", "--config", str(sweep), "--out", str(out), "--resume"]) == 0
    rows = _rows(out / "trials.csv")
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    for trial, mtime in first.items():  # finished trials were kept, not run again
        assert (out / "trials" / trial / "metrics.json").stat().st_mtime_ns == mtime

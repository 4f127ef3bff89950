"""The default world is v1 (issue 14): the CLI's env id, train config, compare agents and
suites, `make demo` and `make bench`; v0 stays reachable by naming it."""

from __future__ import annotations

import re

import gymnasium as gym
import pytest

import mobrob_gym  # noqa: F401  (registers the ids)
from agents.cli import applicable_baselines, main, shipped_models
from agents.cli_parser import DEFAULT_ENV_ID, DEFAULT_PPO_CONFIG, default_ppo_config, pick_env_id
from agents.policies import baseline_names
from agents.ppo_config import env_ids_in, load_ppo_config
from agents.suite import load_suite, repo_root
from benchmarks import run_all

REPO = repo_root()
V0 = "mobrob_gym/PathFollow-v0"
IDS = sorted(k for k in gym.registry if k.startswith("mobrob_gym/"))


class _Stop(Exception):
    """Raised by a stand-in for train/compare once it has seen its arguments."""


def _capture(monkeypatch, module: str, name: str) -> dict:
    seen: dict = {}

    def fake(*args, **kwargs):
        seen["args"], seen["kwargs"] = args, kwargs
        raise _Stop

    monkeypatch.setattr(f"{module}.{name}", fake)
    return seen


def test_the_default_env_id_is_v1_and_the_v0_ids_are_still_registered():
    assert DEFAULT_ENV_ID == "mobrob_gym/PathFollow-v1"
    assert {V0, DEFAULT_ENV_ID} <= set(IDS)


@pytest.mark.parametrize("name", ["default", "full", "tiny"])
def test_the_suites_are_on_v1_and_their_v0_copies_differ_only_in_the_env_id(name):
    suite = load_suite(REPO / f"configs/benchmark/{name}.yaml")
    v0 = load_suite(REPO / f"configs/benchmark/{name}_v0.yaml")
    assert suite.env_id == DEFAULT_ENV_ID and v0.env_id == V0
    assert v0.name == f"{name}_v0"
    assert v0.replace(env_id=suite.env_id, name=suite.name) == suite
    assert load_suite().env_id == DEFAULT_ENV_ID  # the suite without --suite


def test_a_suite_that_names_no_env_id_runs_on_the_default_world(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("tracks: [s_curve]\n")
    assert load_suite(path).env_id == DEFAULT_ENV_ID


def test_every_id_has_a_default_ppo_config_with_its_block():
    assert default_ppo_config(None) == str(DEFAULT_PPO_CONFIG)
    assert DEFAULT_ENV_ID in env_ids_in(DEFAULT_PPO_CONFIG)
    for env_id in IDS:
        path = default_ppo_config(env_id)
        assert env_id in env_ids_in(path), (env_id, path)
        assert path.endswith("ppo_default.yaml") == env_id.endswith("-v0")
    assert pick_env_id(env_ids_in(REPO / "configs/ppo/ppo_default.yaml")) == V0
    assert pick_env_id([V0, DEFAULT_ENV_ID]) == DEFAULT_ENV_ID
    assert pick_env_id([DEFAULT_ENV_ID]) is None  # the only block: the loader takes it


@pytest.mark.parametrize(
    ("argv", "env_id", "config"),
    [
        ([], DEFAULT_ENV_ID, "configs/ppo/ppo_differential-v1.yaml"),
        (["--env-id", "mobrob_gym/PathFollowAckermann-v1"], "mobrob_gym/PathFollowAckermann-v1",
         "configs/ppo/ppo_ackermann-v1.yaml"),
        (["--env-id", V0], V0, "configs/ppo/ppo_default.yaml"),
        (["--config", "configs/ppo/ppo_default.yaml"], V0, "configs/ppo/ppo_default.yaml"),
    ],
)  # fmt: skip
def test_train_without_config_trains_the_ids_committed_config(
    monkeypatch, tmp_path, argv, env_id, config
):
    seen = _capture(monkeypatch, "agents.train", "train")
    with pytest.raises(_Stop):
        main(["train", "--runs-dir", str(tmp_path), *argv])
    (got, _run_dir) = seen["args"]
    assert got == load_ppo_config(REPO / config, env_id)


def test_compare_without_agents_takes_the_v1_models_on_v1_and_the_v0_ones_on_v0(
    monkeypatch, tmp_path
):
    seen = _capture(monkeypatch, "agents.compare", "compare")
    with pytest.raises(_Stop):
        main(["compare", "--reports-dir", str(tmp_path), "--no-video"])
    agents, suite, _out = seen["args"]
    assert suite.env_id == DEFAULT_ENV_ID and suite.name == "default"
    names = baseline_names()
    assert {"pid", "pid:untuned", "stanley", "stanley:untuned"} <= set(agents)  # tuned + untuned
    assert agents[:-1] == applicable_baselines(["differential"])
    assert [a for a in agents if a not in names] == [str(REPO / "models/ppo_differential-v1")]
    assert shipped_models(["ackermann"], "mobrob_gym/PathFollowAckermann-v1") == [
        str(REPO / "models/ppo_ackermann-v1")
    ]
    assert shipped_models(["differential"], V0) == [str(REPO / "models/ppo_differential/model.zip")]
    with pytest.raises(_Stop):
        main(["compare", "--suite", "configs/benchmark/default_v0.yaml", "--reports-dir",
              str(tmp_path), "--no-video"])  # fmt: skip
    agents, suite, _out = seen["args"]
    assert suite.env_id == V0
    assert agents[-1] == str(REPO / "models/ppo_differential/model.zip")


def test_help_says_the_defaults(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "400")  # no wrapping inside a path
    texts = {}
    for command in ("train", "eval", "compare", "video", "play"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        texts[command] = " ".join(capsys.readouterr().out.split())
    assert "default: configs/ppo/ppo_differential-v1.yaml" in texts["train"]
    assert "configs/ppo/ppo_default.yaml for a v0 id" in texts["train"]
    assert f"the shipped suites' is {DEFAULT_ENV_ID}" in texts["eval"]
    assert "configs/benchmark/default.yaml" in texts["eval"]
    assert "models/ppo_<vehicle>-v1 on a v1 id" in texts["compare"]
    for command in ("video", "play"):
        assert f"env id (default: {DEFAULT_ENV_ID})" in texts[command]


def test_make_demo_trains_and_compares_on_the_default_world():
    makefile = (REPO / "Makefile").read_text()
    demo = makefile.split("\ndemo:", 1)[1].split("\n\n", 1)[0]
    (config,) = re.findall(r"--config (\S+)", demo)
    assert env_ids_in(REPO / config) == [DEFAULT_ENV_ID]
    tiny_v1 = load_ppo_config(REPO / config)
    tiny_v0 = load_ppo_config(REPO / "configs/ppo/ppo_tiny.yaml")  # its v0 twin
    assert tiny_v1.hyperparams == tiny_v0.hyperparams
    assert tiny_v1.n_timesteps == tiny_v0.n_timesteps
    assert "mobrob compare" in demo and "--suite" not in demo  # the default suite: v1


def test_run_all_gives_the_one_env_benchmarks_the_v1_id():
    assert run_all.DEFAULT_ENV_ID == DEFAULT_ENV_ID
    for name in run_all.ENV_ID_MODULES:
        source = (REPO / "benchmarks" / f"{name}.py").read_text()
        assert '"--env-id"' in source, name  # the module takes the option
    assert run_all.module_args("bench_paths", None, quick=False, env_id=DEFAULT_ENV_ID) == []
    assert run_all.module_args("bench_env", None, quick=False, env_id=DEFAULT_ENV_ID) == [
        "--env-id",
        DEFAULT_ENV_ID,
    ]
    ppo = run_all.module_args("bench_ppo", None, quick=False, env_id=DEFAULT_ENV_ID)
    assert ppo == ["--env-id", DEFAULT_ENV_ID, "--config", str(DEFAULT_PPO_CONFIG)]
    ppo_v0 = run_all.module_args("bench_ppo", None, quick=False, env_id=V0)
    assert ppo_v0[-1].endswith("configs/ppo/ppo_default.yaml")

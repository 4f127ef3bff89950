"""The v1 agents' machinery: the training track mix, the v1 PPO configs (a tiny training on
v1), and the belief-ablation switch (the zeroed fields decoded from the observation)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from v1_helpers import TINY_SUITE, V1_CONFIGS, tiny

import mobrob_gym
from agents.belief_ablation import (
    BELIEF_FIELDS,
    ZeroFieldsExtractor,
    field_indices,
    summarise,
    zeroing_policy_kwargs,
)
from agents.errors import UsageError
from agents.ppo_config import build_ppo_kwargs, load_ppo_config
from agents.suite import repo_root
from agents.train_tracks import TrainingTrackMix

SCRATCH = repo_root() / "configs" / "ppo" / "ppo_differential_scratch-v1.yaml"


@pytest.mark.parametrize("path", [*(V1_CONFIGS[v] for v in sorted(V1_CONFIGS)), SCRATCH],
                         ids=[*sorted(V1_CONFIGS), "differential_scratch"])  # fmt: skip
def test_v1_configs_load_and_use_the_track_mix(path) -> None:
    cfg = load_ppo_config(path)
    vehicle = next(v for v in V1_CONFIGS if f"ppo_{v}" in path.name)
    assert cfg.env_id == mobrob_gym.V1_VEHICLE_ENV_IDS[vehicle]
    assert cfg.eval_freq > 0 and cfg.eval_suite.endswith("validation.yaml")
    assert cfg.zero_obs_fields is None  # the full model; the ablation sets it
    wrapped = cfg.env_wrappers()(gym.make(cfg.env_id))
    assert isinstance(wrapped, TrainingTrackMix)
    assert set(wrapped.weights) == {"smooth", "tight", "corners", "figure_eight"}
    wrapped.close()
    callbacks = str(cfg.callback or "")
    # three shipped configs start from a cloned follower; the rear tricycle's and the
    # ablation's run PPO from scratch
    cloned = path != SCRATCH and vehicle in ("differential", "tricycle_front", "ackermann")
    assert ("bc_init.BehaviourCloningInit" in callbacks) == cloned


def test_track_mix_resets_the_env_on_its_track() -> None:
    env = TrainingTrackMix(gym.make("mobrob_gym/PathFollowAckermann-v1"))
    r_min = mobrob_gym.describe(env).vehicle.min_turn_radius
    assert r_min > 0 and env.radius >= r_min
    seen = set()
    for seed in range(8):
        env.reset(seed=seed)
        path = env.unwrapped.path
        assert path.to_spec() == env.last_track.to_spec()  # the env runs the drawn track
        s = np.linspace(0.0, path.length, 2001)
        assert np.abs(path.curvature_at(s)).max() <= 1.0 / r_min + 1e-9
        seen.add(env.last_track.name)
        env.step(env.action_space.sample())
    assert "random_figure_eight" in seen and len(seen) >= 3
    first = env.reset(seed=5)[0]
    track5 = env.last_track.to_spec()
    again = env.reset(seed=5)[0]
    assert env.last_track.to_spec() == track5 and np.array_equal(first, again)
    env.reset(options={"track": "s_curve"})  # an explicit request wins
    assert env.unwrapped.path.length == pytest.approx(mobrob_gym.paths.make_track("s_curve").length)
    env.close()


def test_tiny_training_on_v1_with_the_track_mix(tmp_path) -> None:
    from agents.policies import load_agent
    from agents.train import train

    cfg = tiny(load_ppo_config(V1_CONFIGS["differential"]))
    train(cfg, tmp_path / "run", overwrite=True)
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "evaluations.csv"):
        assert (tmp_path / "run" / name).is_file(), name
    assert "TrainingTrackMix" in (tmp_path / "run" / "config.yaml").read_text()
    env = gym.make(cfg.env_id)
    obs, _ = env.reset(seed=0)
    action, _ = load_agent(str(tmp_path / "run")).policy_for(env).predict(obs)
    assert env.action_space.contains(np.asarray(action, dtype=np.float32))
    env.close()


def _layout(env_id: str):
    env = gym.make(env_id)
    layout = mobrob_gym.describe(env).layout
    env.close()
    return layout


def test_ablation_extractor_zeroes_the_belief_fields_only() -> None:
    cfg = load_ppo_config(V1_CONFIGS["tricycle_front"]).replace(zero_obs_fields=BELIEF_FIELDS)
    kwargs = build_ppo_kwargs(cfg)["policy_kwargs"]
    assert kwargs["features_extractor_class"] is ZeroFieldsExtractor
    env = gym.make(cfg.env_id)
    layout = mobrob_gym.describe(env).layout
    obs = np.stack([env.reset(seed=s)[0] for s in range(3)])
    ext = ZeroFieldsExtractor(env.observation_space, **kwargs["features_extractor_kwargs"])
    seen = ext(torch.as_tensor(obs)).numpy()
    before, after = layout.decode(obs), layout.decode(seen)
    for name in layout.names:
        if name in BELIEF_FIELDS:
            assert np.all(after[name] == 0.0), name
            assert np.any(before[name] != 0.0), name  # there was a belief to remove
        else:
            assert np.array_equal(after[name], before[name]), name
    env.close()


def test_ablation_switch_errors() -> None:
    cfg = load_ppo_config(V1_CONFIGS["differential"])
    with pytest.raises(UsageError, match="'ess' is not a field"):
        field_indices(_layout(cfg.env_id), ["ess"])
    with pytest.raises(UsageError, match="list of observation field"):
        cfg.replace(zero_obs_fields="loc_std")
    bad = cfg.replace(zero_obs_fields=("loc_std",))
    with pytest.raises(UsageError, match="features_extractor_class"):
        zeroing_policy_kwargs(bad, {"features_extractor_class": object})


def test_tiny_ablated_training_ignores_the_belief(tmp_path) -> None:
    from agents.policies import load_agent
    from agents.train import train

    base = tiny(load_ppo_config(V1_CONFIGS["differential"]))
    train(base.replace(zero_obs_fields=list(BELIEF_FIELDS)), tmp_path / "abl", overwrite=True)
    assert "zero_obs_fields" in (tmp_path / "abl" / "config.yaml").read_text()
    agent = load_agent(str(tmp_path / "abl"))
    env = gym.make(base.env_id)
    layout = mobrob_gym.describe(env).layout
    obs, _ = env.reset(seed=1)
    policy = agent.policy_for(env)
    other = obs.copy()
    for name in BELIEF_FIELDS:
        f = layout.fields[name]
        other[f.start : f.stop] = 0.9 * env.observation_space.high[f.start : f.stop]
    a, _ = policy.predict(obs, deterministic=True)
    b, _ = policy.predict(other, deterministic=True)
    assert np.array_equal(a, b)  # the belief cannot reach the action
    pos = layout.fields["path_ahead"].start
    other[pos] += 0.5
    c, _ = policy.predict(other, deterministic=True)
    assert not np.array_equal(a, c)  # ... while the other fields do
    env.close()


def test_summarise_reports_paired_differences_with_spread() -> None:
    rows = []
    for seed, (full, abl, orc) in enumerate([(0.9, 0.7, 1.0), (0.8, 0.7, 0.9), (1.0, 0.7, 1.0)]):
        for variant, sr in (("full", full), ("ablated", abl), ("oracle", orc)):
            rows.append({"seed": seed, "variant": variant, "success_rate": sr, "mean_return": sr,
                         "cross_track_rms": 0.1, "collision_rate": 0.0})  # fmt: skip
    text = summarise(rows)
    # full - ablated: diffs 0.2, 0.1, 0.3 -> mean 0.2, std 0.1, d 2.0
    assert "| full − ablated | success_rate | 0.200 | 0.100 | 2.00 | 3 |" in text
    assert "| full | 0.900 ± 0.100 |" in text
    assert "| full − oracle | success_rate | -0.067 |" in text


@pytest.mark.parametrize("vehicle", sorted(V1_CONFIGS))
def test_shipped_v1_models_load_act_and_match_their_config(vehicle: str) -> None:
    """models/ppo_<vehicle>-v1/ (scripts/train_v1.sh): skipped until the model is trained."""
    from agents.policies import load_agent
    from agents.ppo_config import ppo_config_to_yaml

    run = repo_root() / "models" / f"ppo_{vehicle}-v1"
    if not (run / "model.zip").is_file():
        pytest.skip(f"{run} is not trained yet (scripts/train_v1.sh {vehicle})")
    committed = load_ppo_config(V1_CONFIGS[vehicle])
    shipped = load_ppo_config(run / "config.yaml")
    assert ppo_config_to_yaml(shipped) == ppo_config_to_yaml(committed)
    assert (run / "vecnormalize.pkl").is_file() and (run / "progress.csv").is_file()
    env = gym.make(committed.env_id)
    obs, _ = env.reset(seed=0)
    action, _ = load_agent(str(run)).policy_for(env).predict(obs, deterministic=True)
    assert env.action_space.contains(np.asarray(action, dtype=np.float32))
    env.close()


def test_ablation_resumes_trained_runs_and_stored_evaluations(tmp_path, monkeypatch) -> None:
    import agents.evaluate
    import agents.policies
    import agents.train
    from agents.belief_ablation import run_ablation

    calls = {"train": 0, "evaluate": 0}

    def fake_train(cfg, run_dir, overwrite=False):
        calls["train"] += 1
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "model.zip").write_text("stand-in")

    class Result:
        def __init__(self, value):
            self.overall = {"success_rate": value, "mean_return": 10 * value,
                            "cross_track_rms": 0.1, "collision_rate": 0.0}  # fmt: skip

    def fake_evaluate(agent, suite, record="first"):
        calls["evaluate"] += 1
        return Result(0.5 if suite.localisers == ("mcl",) else 0.75)

    monkeypatch.setattr(agents.train, "train", fake_train)
    monkeypatch.setattr(agents.evaluate, "evaluate", fake_evaluate)
    monkeypatch.setattr(agents.policies, "load_agent", lambda path: object())
    cfg, suite = V1_CONFIGS["differential"], TINY_SUITE
    for seed in (0, 1):  # one process per seed
        run_ablation(cfg, [seed], suite, tmp_path, episodes=1)
    assert calls == {"train": 4, "evaluate": 6}  # full + ablated per seed; mcl, oracle, mcl
    rows = run_ablation(cfg, [0, 1], suite, tmp_path, episodes=1)  # collect: nothing re-run
    assert calls == {"train": 4, "evaluate": 6}
    assert sorted((r["seed"], r["variant"]) for r in rows) == [
        (s, v) for s in (0, 1) for v in ("ablated", "full", "oracle")
    ]
    assert {r["variant"]: r["success_rate"] for r in rows}["oracle"] == 0.75
    assert "| full − oracle | success_rate | -0.250 |" in (tmp_path / "summary.md").read_text()
    run_ablation(cfg, [0], suite, tmp_path, episodes=2)  # another suite: evaluated again only
    assert calls == {"train": 4, "evaluate": 9}
    run_ablation(cfg, [0], suite, tmp_path, episodes=2, overwrite=True)  # retrained and re-run
    assert calls == {"train": 6, "evaluate": 12}

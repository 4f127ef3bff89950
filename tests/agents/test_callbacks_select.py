"""The held-out evaluation's model-selection rule (``mobrob: {select_by: ...}``).

The callback runs on scripted validation metrics: ``agents.evaluate.evaluate`` is replaced by
a function that returns the next row of a script, and the model is a stand-in whose saved
``.zip`` holds the step count it was saved at, so the test reads which checkpoint was kept.
"""

from __future__ import annotations

import io
import json
from types import SimpleNamespace

import pytest
from stable_baselines3.common.logger import Logger

import agents.evaluate
import agents.policies
from agents.callbacks import (
    SELECT_RULES,
    HeldOutEvalCallback,
    check_select_by,
    selection_score,
)
from agents.errors import UsageError
from agents.ppo_config import load_ppo_config, ppo_config_from_mapping, ppo_config_to_yaml

ENV_ID = "mobrob_gym/PathFollowAckermann-v1"


def _metrics(success: float, xte: float, ret: float) -> dict[str, float]:
    return {
        "success_rate": success,
        "cross_track_rms": xte,
        "mean_episode_time": 20.0,
        "collision_rate": 1.0 - success,
        "person_collision_rate": 0.0,
        "mean_return": ret,
        "localisation_rmse": 0.02,
    }


class _Model:
    """What HeldOutEvalCallback uses of a PPO model; ``save`` writes the step count."""

    def __init__(self) -> None:
        self.num_timesteps = 0
        self.logger = Logger(folder=None, output_formats=[])

    def get_vec_normalize_env(self) -> None:
        return None

    def save(self, buf: io.BytesIO) -> None:
        buf.write(str(self.num_timesteps).encode())


@pytest.fixture
def scripted(monkeypatch):
    """``run(callback, rows)``: one evaluation per row at steps 1000, 2000, ..."""

    def run(callback: HeldOutEvalCallback, rows: list[dict[str, float]], start: int = 0):
        queue = list(rows)
        monkeypatch.setattr(
            agents.evaluate,
            "evaluate",
            lambda agent, suite, record: SimpleNamespace(overall=queue.pop(0)),
        )
        monkeypatch.setattr(agents.policies, "PPOAgent", lambda *a, **k: object())
        model = _Model()
        callback.model = model
        for i in range(len(rows)):
            model.num_timesteps = start + 1000 * (i + 1)
            callback.evaluate_now()

    return run


# the second checkpoint: the same success, a higher return, a worse cross-track RMS
ROWS = [_metrics(1.0, 0.026, 98.4), _metrics(1.0, 0.031, 120.0)]


def _kept_step(run_dir) -> int:
    return int((run_dir / "best_model.zip").read_bytes())


def test_default_rule_keeps_the_lower_xte_on_a_success_tie(tmp_path, scripted) -> None:
    cb = HeldOutEvalCallback(None, tmp_path, freq=1000)
    assert cb.select_by == "success_xte"
    scripted(cb, ROWS)
    assert _kept_step(tmp_path) == 1000
    best = json.loads((tmp_path / "best.json").read_text())
    assert best["timesteps"] == 1000 and best["select_by"] == "success_xte"
    assert best["score"] == [1.0, -0.026]
    assert len((tmp_path / "evaluations.csv").read_text().splitlines()) == 3  # header + 2


def test_success_return_keeps_the_higher_return_on_a_success_tie(tmp_path, scripted) -> None:
    cb = HeldOutEvalCallback(None, tmp_path, freq=1000, select_by="success_return")
    scripted(cb, ROWS)
    assert _kept_step(tmp_path) == 2000
    best = json.loads((tmp_path / "best.json").read_text())
    assert best["timesteps"] == 2000 and best["mean_return"] == 120.0
    assert best["select_by"] == "success_return" and best["score"] == [1.0, 120.0]


def test_success_comes_first_under_both_rules(tmp_path, scripted) -> None:
    # a higher return and a lower cross-track RMS do not outweigh a lower success rate
    rows = [_metrics(1.0, 0.040, 50.0), _metrics(0.75, 0.020, 150.0)]
    for rule in SELECT_RULES:
        run = tmp_path / rule
        run.mkdir()
        scripted(HeldOutEvalCallback(None, run, freq=1000, select_by=rule), rows)
        assert _kept_step(run) == 1000, rule


def test_resume_reads_the_rule_and_its_best(tmp_path, scripted) -> None:
    scripted(HeldOutEvalCallback(None, tmp_path, freq=1000, select_by="success_return"), ROWS)
    resumed = HeldOutEvalCallback(None, tmp_path, freq=1000, select_by="success_return")
    assert resumed.best == (1.0, 120.0)
    # after the resume: a lower return does not replace the best, a higher one does
    scripted(resumed, [_metrics(1.0, 0.020, 110.0), _metrics(1.0, 0.050, 121.0)], start=2000)
    assert _kept_step(tmp_path) == 4000
    with pytest.raises(ValueError, match=r"select_by 'success_return'.*'success_xte'"):
        HeldOutEvalCallback(None, tmp_path, freq=1000)  # picked by another rule


def test_an_old_best_json_without_the_rule_loads_for_success_xte(tmp_path, scripted) -> None:
    old = {"timesteps": 25000, **_metrics(1.0, 0.026, 98.4)}  # as written before the rule
    (tmp_path / "best.json").write_text(json.dumps(old))
    cb = HeldOutEvalCallback(None, tmp_path, freq=1000)
    assert cb.best == (1.0, -0.026)
    scripted(cb, [_metrics(1.0, 0.030, 130.0)], start=25000)
    assert not (tmp_path / "best_model.zip").exists()  # the old best stays
    with pytest.raises(ValueError, match="success_xte"):
        HeldOutEvalCallback(None, tmp_path, freq=1000, select_by="success_return")


def test_bad_rule_is_refused_with_the_key_named(tmp_path) -> None:
    with pytest.raises(ValueError, match=r"select_by must be one of success_xte, success_return"):
        HeldOutEvalCallback(None, tmp_path, freq=1000, select_by="return")
    with pytest.raises(ValueError, match=r"mobrob\.select_by"):
        check_select_by(None)
    own = {"eval_suite": "configs/benchmark/validation.yaml", "eval_freq": 1000}
    with pytest.raises(UsageError, match=r"mobrob\.select_by must be one of .*got 'xte'"):
        ppo_config_from_mapping(ENV_ID, {"n_timesteps": 100}, {**own, "select_by": "xte"})


def test_config_key_defaults_to_todays_rule_and_round_trips(tmp_path) -> None:
    plain = ppo_config_from_mapping(ENV_ID, {"n_timesteps": 100})
    assert plain.select_by == "success_xte"
    chosen = plain.replace(select_by="success_return")
    path = tmp_path / "config.yaml"
    path.write_text(ppo_config_to_yaml(chosen))
    assert load_ppo_config(path).select_by == "success_return"


def test_selection_score_orders_by_the_rules_metrics() -> None:
    m = _metrics(0.875, 0.03, 104.1)
    assert selection_score(m, "success_xte") == (0.875, -0.03)
    assert selection_score(m, "success_return") == (0.875, 104.1)


@pytest.mark.parametrize("vehicle", ["ackermann", "tricycle_front"])
def test_steered_v1_configs_select_by_return_over_16_validation_episodes(vehicle) -> None:
    config = load_ppo_config(f"configs/ppo/ppo_{vehicle}-v1.yaml")
    assert config.select_by == "success_return"
    assert config.eval_episodes == 8 and config.eval_freq == 25_000
    assert config.eval_suite == "configs/benchmark/validation.yaml"

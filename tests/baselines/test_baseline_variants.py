"""Tuned defaults and the hand-set ones by name (``pid:untuned``): valid, loadable, distinct."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym
from baselines import BASELINE_NAMES, CONTROLLER_NAMES, applies_to, default_params, make_controller
from baselines.registry import CONFIG_DIR, VARIANTS
from mobrob_gym.config import load_yaml

REPO = CONFIG_DIR.parents[1]

VEHICLES = ("differential", "tricycle_front", "tricycle_rear", "ackermann")
V1_IDS = mobrob_gym.V1_VEHICLE_ENV_IDS


def test_every_controller_has_an_untuned_name() -> None:
    assert VARIANTS == ("untuned",)
    assert set(BASELINE_NAMES) == set(CONTROLLER_NAMES) | {f"{n}:untuned" for n in CONTROLLER_NAMES}
    for bad in ("pid:tuned", "pid:", "pd:untuned", ":untuned"):
        with pytest.raises(ValueError, match="unknown controller"):
            default_params(bad, "differential")


def test_untuned_gives_the_hand_set_parameters() -> None:
    # the values the repository shipped before the v1 tuning (configs/baselines/untuned/)
    p = default_params("pid:untuned", "ackermann")
    assert (p.cruise_speed, p.lookahead, p.kp) == (0.6, 0.6, 2.0)
    assert (p.ki, p.kd, p.speed_gain) == (0.1, 0.05, 0.8)  # the dataclass defaults
    pp = default_params("pure_pursuit:untuned", "ackermann")
    assert (pp.min_lookahead, pp.max_lookahead) == (0.4, 1.0)
    st = default_params("stanley:untuned", "differential")
    assert (st.k, st.front_distance) == (1.5, 0.3)
    stg = default_params("stop_turn_go:untuned", "differential")
    assert (stg.cruise_speed, stg.turn_speed) == (0.5, 1.5)
    assert default_params("steering:untuned", "tricycle_rear").radius == 0.06


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_tuned_configs_are_valid_and_differ_from_untuned(vehicle: str) -> None:
    data = load_yaml(CONFIG_DIR / f"{vehicle}.yaml")
    untuned = load_yaml(CONFIG_DIR / "untuned" / f"{vehicle}.yaml")
    assert set(data) == set(untuned) <= set(CONTROLLER_NAMES)
    changed = 0
    for name in data:
        tuned, hand = default_params(name, vehicle), default_params(f"{name}:untuned", vehicle)
        assert type(tuned) is type(hand)
        changed += tuned != hand
        # every searched value lies in the sweep's space (the sweeps start from the hand-set
        # parameters, so a section may also keep them where no trial beat them)
        space = load_yaml(REPO / "configs" / "sweep" / f"baselines_v1_{name}.yaml")["space"]
        for key, spec in space.items():
            ((domain, (lo, hi)),) = spec.items()
            assert domain in ("uniform", "loguniform")
            assert lo <= getattr(tuned, key) <= hi or getattr(tuned, key) == getattr(hand, key)
    assert changed >= 1  # the search moved at least one follower of each vehicle


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_tuned_and_untuned_load_by_name_and_act(vehicle: str) -> None:
    from agents.policies import load_agent

    env = gym.make(V1_IDS[vehicle])
    obs, _ = env.reset(seed=3)
    spec = mobrob_gym.describe(env).vehicle
    for name in BASELINE_NAMES:
        if not applies_to(name, spec):
            assert name.split(":")[0] == "stop_turn_go" and vehicle != "differential"
            continue
        agent = load_agent(name)
        assert agent.name == name and agent.kind == "baseline"
        action, _ = agent.policy_for(env).predict(obs, deterministic=True)
        assert env.action_space.contains(action.astype(np.float32)), name
        assert make_controller(name, env).params == default_params(name, vehicle)
    env.close()

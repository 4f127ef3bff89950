"""The controllers in the real env, through stable-baselines3's evaluate_policy on DummyVecEnvs:
they run on every registered id they apply to, and with the oracle localiser they complete the
line and the circle on every vehicle (and stop-turn-go the square and the zigzag)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import mobrob_gym
from baselines import CONTROLLER_NAMES, applies_to, make_controller

ENV_IDS = {
    "differential": "mobrob_gym/PathFollow-v0",
    "tricycle_front": "mobrob_gym/PathFollowTricycleFront-v0",
    "tricycle_rear": "mobrob_gym/PathFollowTricycleRear-v0",
    "ackermann": "mobrob_gym/PathFollowAckermann-v0",
}
CAN_TURN_IN_PLACE = {"differential"}
SCALE = 0.5  # named tracks at half size: short episodes
PAIRS = [
    (name, kind)
    for name in CONTROLLER_NAMES
    for kind in ENV_IDS
    if name != "stop_turn_go" or kind in CAN_TURN_IN_PLACE
]


def _track(name: str) -> dict:
    return {"name": name, "scale": SCALE}


def _venv(kind: str, tracks: list[str], **kwargs) -> DummyVecEnv:
    """A DummyVecEnv of one Monitor-wrapped env of ``kind`` per track (scaled down)."""
    env_id = ENV_IDS[kind]
    venv = DummyVecEnv(
        [lambda t=t: Monitor(gym.make(env_id, track=_track(t), **kwargs)) for t in tracks]
    )
    venv.seed(0)
    return venv


def _evaluate(ctrl, venv: DummyVecEnv, episodes: int) -> tuple[list[bool], list[float]]:
    """Run ``episodes`` episodes; the final-step ``is_success`` and the returns."""
    finals: list[bool] = []

    def on_step(local: dict, _globals: dict) -> None:
        if local["done"]:
            finals.append(bool(local["info"]["is_success"]))

    returns, _ = evaluate_policy(
        ctrl,
        venv,
        n_eval_episodes=episodes,
        deterministic=True,
        return_episode_rewards=True,
        callback=on_step,
        warn=False,
    )
    return finals, returns


def test_applicability_matches_the_env_specs() -> None:
    for kind, env_id in ENV_IDS.items():
        env = gym.make(env_id)
        spec = mobrob_gym.describe(env).vehicle
        assert spec.kind == kind
        assert applies_to("stop_turn_go", spec) == (kind in CAN_TURN_IN_PLACE)
        env.close()


@pytest.mark.parametrize("kind", list(ENV_IDS))
def test_positive_curvature_turns_left(kind: str) -> None:
    """The actuation's sign conventions match the vehicles: a left curvature yaws left."""
    from baselines.actuation import Actuation

    env = gym.make(ENV_IDS[kind], localiser="oracle", track=_track("line"))
    env.reset(seed=0)
    act = Actuation(mobrob_gym.describe(env).vehicle)
    action = act.from_curvature(np.array([0.4]), np.array([1.0]))[0].astype(np.float32)
    for _ in range(20):
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert info["true_pose"][2] > 0.2
    env.close()


def _names(kind: str) -> list[str]:
    return [name for name, k in PAIRS if k == kind]


@pytest.mark.parametrize("kind", list(ENV_IDS))
def test_evaluate_policy_runs_with_mcl(kind: str) -> None:
    """The default localiser, short episodes (time limit): the batch path end to end."""
    venv = _venv(kind, ["line", "circle"], max_episode_steps=40)
    for name in _names(kind):
        finals, returns = _evaluate(make_controller(name, venv), venv, episodes=4)
        assert len(finals) == 4, name
        assert all(math.isfinite(r) for r in returns), name
    venv.close()


@pytest.mark.parametrize("kind", list(ENV_IDS))
def test_completes_line_and_circle_with_oracle(kind: str) -> None:
    venv = _venv(kind, ["line", "circle"], localiser="oracle")
    results = {}
    for name in _names(kind):
        results[name], _ = _evaluate(make_controller(name, venv), venv, episodes=2)
    failed = {name: f for name, f in results.items() if f != [True, True]}
    assert not failed, f"{kind}: final is_success (line, circle) {failed}"
    venv.close()


def test_stop_turn_go_completes_square_and_zigzag() -> None:
    venv = _venv("differential", ["square", "zigzag"], localiser="oracle")
    finals, _ = _evaluate(make_controller("stop_turn_go", venv), venv, episodes=2)
    assert finals == [True, True], f"stop_turn_go: final is_success (square, zigzag) {finals}"
    venv.close()

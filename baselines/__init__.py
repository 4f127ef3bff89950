"""Classical path followers as drop-in policies for the mobrob_gym environments.

::

    from baselines import make_controller
    ctrl = make_controller("pure_pursuit", env)           # env: gym env, VecEnv or description
    action, _ = ctrl.predict(obs)                          # (D,) -> (2,), or (n, D) -> (n, 2)

``predict`` has stable-baselines3's signature, so
``stable_baselines3.common.evaluation.evaluate_policy(ctrl, vec_env)`` runs a controller
unchanged. Controllers (:data:`CONTROLLER_NAMES`):

- ``stop_turn_go``: drive to the break point, stop, turn on the spot (differential only);
- ``pid``: the R-team's carrot on the path with a heading PID and a proportional speed;
- ``steering``: Reynolds' corridor steering behaviour (predict, project, seek);
- ``pure_pursuit``: regulated pure pursuit (Nav2);
- ``stanley``: Stanley's front-axle law.

Defaults per vehicle kind (tuned on the v1 validation tracks) are in
``configs/baselines/<kind>.yaml``; the hand-set ones by name, ``"pid:untuned"`` etc.
(:data:`BASELINE_NAMES`, from ``configs/baselines/untuned/<kind>.yaml``). This package imports only
``mobrob_gym``'s public API (and numpy).
"""

from __future__ import annotations

from baselines.base import Controller, SpeedParams
from baselines.pid_follower import PIDFollower, PIDParams
from baselines.pure_pursuit import PurePursuit, PurePursuitParams
from baselines.registry import (
    BASELINE_NAMES,
    CONTROLLER_NAMES,
    CONTROLLERS,
    applies_to,
    default_params,
    make_controller,
)
from baselines.stanley import Stanley, StanleyParams
from baselines.steering import SteeringBehaviour, SteeringParams
from baselines.stop_turn_go import StopTurnGo, StopTurnGoParams

__all__ = [
    "BASELINE_NAMES",
    "CONTROLLERS",
    "CONTROLLER_NAMES",
    "Controller",
    "PIDFollower",
    "PIDParams",
    "PurePursuit",
    "PurePursuitParams",
    "SpeedParams",
    "Stanley",
    "StanleyParams",
    "SteeringBehaviour",
    "SteeringParams",
    "StopTurnGo",
    "StopTurnGoParams",
    "applies_to",
    "default_params",
    "make_controller",
]

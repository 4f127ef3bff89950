"""Start a PPO policy at a chosen mean action: the ``ActionMeanInit`` callback.

SB3 initialises the Gaussian policy's mean layer (``action_net``) with a tiny gain, so a new
policy's mean action is about 0 in every dimension: for mobrob_gym, speed 0. A vehicle that
cannot turn on the spot then explores by rocking forwards and backwards around a standstill
(half its sampled speed commands are reverse), and what it learns first is to creep: the
rear-steered tricycle's v1 model still rocks at 1.5M steps (speed command p10/p90 about
-0.6/+0.6 with the wheel at its stop; docs/agents_v1.md). This callback sets the bias of
``action_net`` once, before the first rollout of a new run (not on ``--resume``), so the
policy starts by driving forwards at ``bias[0]`` of the top speed and learns to steer at
speed; the weights stay SB3's, and learning may move the bias anywhere.

It is a zoo callback entry (rl-baselines3-zoo reads the same key)::

    callback:
      - agents.action_init.ActionMeanInit:
          bias: [0.5, 0.0]   # [-] mean (speed, turn) command, in the action space's units
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["ActionMeanInit"]


class ActionMeanInit(BaseCallback):
    """Set the policy's ``action_net`` bias to ``bias`` before a new run's first rollout.

    Args:
        bias: the mean action per dimension [-] (in [-1, 1], the action space's units).
    """

    def __init__(self, bias: Sequence[float], verbose: int = 0) -> None:
        super().__init__(verbose)
        values = [float(b) for b in bias]
        if not values or any(not -1.0 <= b <= 1.0 for b in values):
            raise ValueError(
                f"bias must be a list of mean actions in [-1, 1] [-], got {list(bias)!r}"
            )
        self.bias = values

    def _on_training_start(self) -> None:
        if self.model.num_timesteps > 0:
            return  # a resumed run keeps what it has learned
        net = self.model.policy.action_net
        if net.bias.shape[0] != len(self.bias):
            raise ValueError(
                f"bias has {len(self.bias)} values for an action of {net.bias.shape[0]}"
            )
        with torch.no_grad():
            net.bias.copy_(torch.as_tensor(self.bias, dtype=net.bias.dtype))

    def _on_step(self) -> bool:
        return True

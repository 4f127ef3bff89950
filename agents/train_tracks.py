"""The training track mix: each training episode on a random track of a random kind.

:class:`TrainingTrackMix` is a Gymnasium wrapper for the PPO config's ``env_wrapper`` (the
zoo's key, so ``rl_zoo3.train`` runs it too)::

    env_wrapper:
      - agents.train_tracks.TrainingTrackMix:
          weights: {smooth: 1, tight: 1, corners: 1, figure_eight: 1}

At every reset it draws a track from :func:`mobrob_gym.paths.track_mix.random_mixed_track`
(kinds: smooth, tight bends at the turning limit, corners, self-crossing figure-eights) and
resets the env on it (``reset(options={"track": ...})``, the env's own option). Nothing else
changes: the observation and action spaces, the reward, the map built around the track. So it
is ``training_only``: the held-out validation during training (``mobrob.eval_freq``) runs the
bare env on its own tracks, and the benchmark suites' tracks never reach training.

The tracks' smallest radius is ``max(turn_radius_margin * r_min, min_radius)`` with ``r_min``
the vehicle's ``min_turn_radius`` (its config; 0 for the differential robot, which then gets
``min_radius`` and sharp corners). The draws come from a Generator seeded by the reset seed
(``reset(seed=s)``), else by the env's own ``np_random``: same seeds, same tracks.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from mobrob_gym.config import check_positive
from mobrob_gym.paths.track_mix import check_kind_weights, random_mixed_track

__all__ = ["DEFAULT_WEIGHTS", "TrainingTrackMix"]

DEFAULT_WEIGHTS = {"smooth": 1.0, "tight": 1.0, "corners": 1.0, "figure_eight": 1.0}
_TAG = 0x7AC5  # mixed into the reset seed: the track draws are their own stream [-]


class TrainingTrackMix(gym.Wrapper):
    """Reset each episode on a random track of a kind drawn by ``weights`` (module docstring).

    Args:
        env: a mobrob_gym env (wrapped or not).
        weights: kind -> relative weight [-] (:data:`mobrob_gym.paths.track_mix.TRACK_MIX_KINDS`).
        extent: the tracks stay in a square of this side [m] (the corridor walls inside it).
        length: length of the open kinds [m]; None: the env's ``track.random_length``.
        turn_radius_margin: the tracks' smallest radius over the vehicle's [-].
        min_radius: the least smallest radius [m] (a vehicle that turns on the spot).
    """

    training_only = True  # changes only the training episodes' reset (agents.ppo_config)

    def __init__(
        self,
        env: gym.Env,
        weights: Mapping[str, float] | None = None,
        extent: float = 12.0,
        length: float | None = None,
        turn_radius_margin: float = 1.1,
        min_radius: float = 0.6,
    ) -> None:
        super().__init__(env)
        import mobrob_gym

        self.weights = check_kind_weights(DEFAULT_WEIGHTS if weights is None else weights)
        self.extent = check_positive("extent", extent, "m")
        check_positive("turn_radius_margin", turn_radius_margin)
        check_positive("min_radius", min_radius, "m")
        cfg = env.unwrapped.config
        vehicle = mobrob_gym.describe(env).vehicle
        self.vehicle_min_radius = float(vehicle.min_turn_radius)  # [m]
        self.radius = max(turn_radius_margin * self.vehicle_min_radius, min_radius)  # [m]
        self.sharp_corners = bool(vehicle.can_turn_in_place)
        self.length = cfg.track.random_length if length is None else length
        check_positive("length", self.length, "m")
        self.corridor = cfg.track.corridor
        wall = max(cfg.map.wall_distance, self.corridor)  # as the env keeps its walls apart
        self._room = {"margin": wall - self.corridor, "self_clearance": 2.0 * wall + 0.2}
        self._rng: np.random.Generator | None = None
        self.last_track: Any = None  # the last episode's Path

    def draw_track(self, rng: np.random.Generator) -> Any:
        """One track (a :class:`~mobrob_gym.paths.Path`) from ``rng``."""
        half = 0.5 * self.extent
        return random_mixed_track(
            rng,
            self.weights,
            min_turn_radius=self.radius,
            bounds=(-half, -half, half, half),
            corridor=self.corridor,
            length=self.length,
            sharp_corners=self.sharp_corners,
            **self._room,
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), _TAG])
        elif self._rng is None:
            self._rng = np.random.default_rng(
                [int(self.env.unwrapped.np_random.integers(2**63)), _TAG]
            )
        options = dict(options or {})
        if "track" not in options:  # an explicit track asked for wins
            self.last_track = self.draw_track(self._rng)
            options["track"] = {"name": "explicit", "spec": self.last_track.to_spec()}
        return self.env.reset(seed=seed, options=options)

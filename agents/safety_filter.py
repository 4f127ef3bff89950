"""PPO with the followers' safety stop: ``mobrob: {safety_stop: true}`` in a PPO config.

The classical followers end every step in :class:`baselines.safety.SafetyStop`: while the
scan shows something in the way of the commanded arc, the speed command is scaled down to a
standstill ``stop_distance`` [m] before it (the turn command is kept). This module puts the
same stop, with the same parameters, between a PPO policy and the env:

- **Training** (:class:`SafetyStopWrapper`, an env wrapper that :func:`agents.train.train`
  puts innermost, around the Monitor-wrapped env): the action PPO samples (clipped to the
  action space by SB3) is filtered with the observation it was computed from, so the
  policy learns with the stop as part of the world (its reward, its collisions and its
  stalls are those of the filtered action; PPO's log-probabilities stay those of the
  sampled action, which is what the policy gradient needs).
- **Evaluation** (:class:`SafetyStopPolicy`, around a PPO agent's predictor): the
  deterministic action passes the same stop before it goes to the env. The switch is
  carried by the model itself: training stores the parameters on the PPO object
  (``model.mobrob_safety_stop``, which stable-baselines3 saves into every ``.zip``:
  ``model.zip``, ``best_model.zip``, the checkpoints) and :class:`agents.policies.PPOAgent`
  reads it back (else from the run's ``config.yaml``), so ``mobrob eval``, ``mobrob
  compare``, the leaderboard, the videos and the training's own validation run a model with
  the filter it was trained with, without a flag, and cannot drop it by mistake.

Config forms (the ``mobrob:`` section): ``safety_stop: true`` (the followers' defaults,
:class:`baselines.safety.SafetyStopParams`), ``safety_stop: {stop_distance: 0.25, ...}``
(those defaults with some fields changed), ``false`` or absent (no filter). Without a
``scan`` field in the observation (the v0 layouts) the stop does nothing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.errors import UsageError
from baselines.safety import SafetyStop, SafetyStopParams

__all__ = [
    "SafetyStopPolicy",
    "SafetyStopWrapper",
    "safety_params",
    "safety_stop_for",
    "safety_stop_of",
]

#: the attribute of the PPO object that carries the config value into every saved .zip
MODEL_ATTR = "mobrob_safety_stop"


def safety_params(value: Any, where: str = "mobrob.safety_stop") -> SafetyStopParams | None:
    """The :class:`SafetyStopParams` of a config value (None: no filter).

    ``True`` gives the followers' defaults, a mapping those defaults with its fields changed,
    ``False``/None no filter; anything else raises :class:`UsageError` naming the key.
    """
    if value is None or value is False:
        return None
    if value is True:
        return SafetyStopParams()
    if not isinstance(value, Mapping):
        raise UsageError(
            f"{where} must be true, false or a mapping of SafetyStopParams fields "
            f"(e.g. {{stop_distance: 0.25}}), got {value!r}"
        )
    names = [f.name for f in dataclasses.fields(SafetyStopParams)]
    for key in value:
        if key not in names:
            from mobrob_gym.config import closest_key_hint

            raise UsageError(
                f"{where}: unknown key {key!r} (fields: {', '.join(names)})"
                + closest_key_hint(str(key), names)
            )
    try:
        params = SafetyStopParams(**dict(value))
    except ValueError as exc:
        raise UsageError(f"{where}: {exc}") from None
    return params if params.enabled else None


def safety_stop_for(params: SafetyStopParams, env: Any) -> SafetyStop:
    """The :class:`SafetyStop` of ``params`` for ``env``'s vehicle and observation layout."""
    import mobrob_gym

    description = mobrob_gym.describe(env)
    return SafetyStop(params, description.vehicle, description.layout)


def _decoded(stop_layout: Any, obs: Any) -> tuple[dict[str, np.ndarray], bool]:
    flat = np.asarray(obs, dtype=np.float64)
    single = flat.ndim == 1
    if single:
        flat = flat[None, :]
    flat = np.where(np.isnan(flat), 0.0, flat)
    return stop_layout.decode(flat), single


class SafetyStopWrapper(gym.Wrapper):
    """Training side: the env's action passes the followers' safety stop (module docstring).

    Args:
        env: a mobrob_gym env (``mobrob_gym.describe`` must know it).
        **params: :class:`baselines.safety.SafetyStopParams` fields (the config's mapping;
            none: the defaults).
    """

    def __init__(self, env: gym.Env, **params: Any) -> None:
        super().__init__(env)
        import mobrob_gym

        self.params = safety_params(dict(params) or True, "SafetyStopWrapper")
        self.layout = mobrob_gym.describe(env).layout
        self.stop = safety_stop_for(self.params, env) if self.params is not None else None
        self._obs: Any = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def filter(self, action: Any) -> np.ndarray:
        """``action`` after the stop, given the last observation (float32, the env's shape)."""
        act = np.asarray(action, dtype=np.float64).reshape(1, -1)
        if self.stop is None or not self.stop.active or self._obs is None:
            return act[0].astype(np.float32)
        fields, _ = _decoded(self.layout, self._obs)
        act = np.minimum(np.maximum(act, -1.0), 1.0)
        return self.stop.apply(fields, act)[0].astype(np.float32)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(self.filter(action))
        self._obs = obs
        return obs, reward, terminated, truncated, info


class SafetyStopPolicy:
    """Evaluation side: ``inner.predict``'s actions passed through the safety stop.

    Args:
        inner: a predictor (SB3's ``predict`` signature) on the raw observations.
        stop: the :class:`SafetyStop` for the env.
        layout: the env's ``ObservationLayout`` (decodes the raw observation).
    """

    def __init__(self, inner: Any, stop: SafetyStop, layout: Any) -> None:
        self.inner = inner
        self.stop = stop
        self.layout = layout

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        actions, state = self.inner.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )
        if not self.stop.active:
            return actions, state
        fields, single = _decoded(self.layout, observation)
        act = np.asarray(actions, dtype=np.float64).reshape(-1, 2)
        act = np.minimum(np.maximum(act, -1.0), 1.0)
        out = self.stop.apply(fields, act).astype(np.float32)
        return (out[0] if single else out), state


def safety_stop_of(model: Any, run_dir: Path | None = None) -> SafetyStopParams | None:
    """The safety stop a PPO model was trained with: ``model.mobrob_safety_stop`` (saved in
    its .zip), else ``mobrob.safety_stop`` of ``run_dir/config.yaml``, else None."""
    if MODEL_ATTR in getattr(model, "__dict__", {}):
        return safety_params(getattr(model, MODEL_ATTR), f"{MODEL_ATTR} of the model")
    if run_dir is not None and (Path(run_dir) / "config.yaml").is_file():
        from mobrob_gym.config import load_yaml

        section = load_yaml(Path(run_dir) / "config.yaml").get("mobrob") or {}
        if isinstance(section, Mapping):
            return safety_params(section.get("safety_stop"), f"{run_dir}/config.yaml")
    return None

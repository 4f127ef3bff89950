"""PPO training configuration: a genuine rl-baselines3-zoo hyperparameter file, read as data.

A file maps env ids to the zoo's hyperparameter blocks, and holds ``mobrob train``'s own keys
in a top-level ``mobrob:`` section, which the zoo never reads (it reads ``file[env_id]``, else
``file["default"]``)::

    mobrob_gym/PathFollow-v0:
      n_envs: 8                 # parallel envs [-] (zoo default 1)
      n_timesteps: 1_000_000    # total env steps [steps]; !!float 1e6 works too
      policy: MlpPolicy
      n_steps: 256              # rollout length per env [steps]
      batch_size: 512
      learning_rate: lin_3.0e-4 # or a number; "lin_X": linear decay from X to 0
      policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh)"
      normalize: "dict(norm_obs=True, norm_reward=True)"   # or true, or a mapping
      env_kwargs: {localiser: mcl, track: random}
      # optional, as in the zoo: monitor_kwargs, env_wrapper, vec_env_wrapper, callback,
      # frame_stack (an int: VecFrameStack)
    mobrob:                     # mobrob train's keys (the zoo skips this section)
      seed: 0                   # seeds torch, numpy and the envs [-]
      eval_suite: configs/benchmark/validation.yaml   # held-out tracks for the best model
      eval_freq: 50_000         # [steps], 0: no evaluation during training
      eval_episodes: 2          # per suite cell (omitted: the suite's own)
      checkpoint_freq: 100_000  # [steps], 0: only at the end and on Ctrl-C
      keep_checkpoints: 5       # newest checkpoints kept [-]
      vec_env: dummy            # dummy | subproc (agents.vec)
      max_episode_steps: null   # a TimeLimit [steps] on top of the env's episode.time_limit
      select_by: success_xte    # best checkpoint: success, then lower cross-track RMS;
                                # success_return: success, then higher mean return
      mobrob_gym/PathFollowAckermann-v0: {eval_freq: 0}   # optional: one env id's overrides

``mobrob train`` reads the zoo's forms: the Python strings the zoo ``eval``-s
(``policy_kwargs``, ``normalize``, ``monitor_kwargs``) are parsed with a whitelist
(:mod:`agents.zoo_syntax`: literals, ``dict(...)``, ``nn.<Name>``; nothing is eval-ed); the
wrapper and callback entries are dotted class paths (``pkg.mod.Class`` or
``{pkg.mod.Class: {kwargs}}``, or a list of them). A data form is accepted too:
``policy_kwargs: {net_arch: [64, 64], activation_fn: tanh}`` (the zoo itself would fail on it).
Every other key of a block must be an argument of ``stable_baselines3.PPO``; an unknown key
raises an error naming the closest valid one, and a ``mobrob:`` key inside a block says to
move it (the zoo would pass it to PPO and fail). PyYAML reads ``1e6`` and ``3e-4`` as strings
(YAML 1.1 needs a dot and a signed exponent): such strings raise an error that says what to
write.

Differences from the zoo: VecFrameStack wraps the envs before VecNormalize (the zoo: after),
``learning_rate`` schedules must be ``lin_X``, the policy must be one of PPO's names
(``MlpPolicy``, ``CnnPolicy``, ``MultiInputPolicy``), and the held-out evaluation
(``eval_freq > 0``) runs the bare env, so it cannot be combined with a wrapper (other than a
``training_only`` env wrapper); ``frame_stack`` goes with it, as the model carries the
stacking into every evaluation (:class:`agents.policies.FrameStackPolicy`).
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from agents.errors import UsageError
from agents.zoo_syntax import import_class, parse_zoo_expr, wrapper_specs, zoo_expr
from mobrob_gym.config import closest_key_hint, load_yaml, to_dict

__all__ = [
    "ACTIVATIONS",
    "MOBROB_SECTION",
    "OWN_KEYS",
    "PPOConfig",
    "build_policy_kwargs",
    "build_ppo_kwargs",
    "env_ids_in",
    "load_ppo_config",
    "ppo_config_from_mapping",
    "ppo_config_to_yaml",
]

#: Activation names accepted in a data-form ``policy_kwargs.activation_fn`` -> torch.nn names.
ACTIVATIONS = {
    "tanh": "Tanh",
    "relu": "ReLU",
    "elu": "ELU",
    "leaky_relu": "LeakyReLU",
    "gelu": "GELU",
    "silu": "SiLU",
}

#: The top-level section that holds mobrob train's own keys (the zoo never reads it).
MOBROB_SECTION = "mobrob"
#: mobrob train's own keys: in the ``mobrob:`` section, never in a zoo block.
OWN_KEYS = ("seed", "eval_suite", "eval_freq", "eval_episodes", "checkpoint_freq",
            "keep_checkpoints", "vec_env", "max_episode_steps", "zero_obs_fields",
            "safety_stop", "select_by")  # fmt: skip
#: The zoo's keys of a block that are not PPO arguments.
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "policy_kwargs", "normalize", "env_kwargs",
            "monitor_kwargs", "env_wrapper", "vec_env_wrapper", "callback",
            "frame_stack")  # fmt: skip
_NOT_HYPERPARAMS = {"self", "policy", "env", "tensorboard_log", "verbose", "seed", "device",
                    "_init_setup_model", "policy_kwargs"}  # fmt: skip
_ZOO_SECTIONS = ("default", "atari")  # zoo blocks that are not env ids
VEC_ENVS = ("dummy", "subproc")
POLICIES = ("MlpPolicy", "CnnPolicy", "MultiInputPolicy")
_SCHEDULABLE = {"learning_rate", "clip_range", "clip_range_vf"}
_FLOAT_RE = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _ppo_params() -> dict[str, inspect.Parameter]:
    from stable_baselines3 import PPO

    params = inspect.signature(PPO.__init__).parameters
    return {k: v for k, v in params.items() if k not in _NOT_HYPERPARAMS}


def _number_hint(key: str, value: Any, want: str) -> str:
    """The message for a number that YAML read as a string (``1e6``, ``3e-4``)."""
    if isinstance(value, str) and _FLOAT_RE.match(value.strip()):
        num = float(value)
        fix = f"{int(num):_}" if want.endswith("integer") and num.is_integer() else f"{num!r}"
        return (
            f"{key} must be {want}, got the string {value!r}: PyYAML reads numbers like "
            f"1e6 or 3e-4 as strings; write {fix} (or !!float {value})"
        )
    return f"{key} must be {want}, got {value!r}"


def _check_int(key: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise UsageError(_number_hint(key, value, "an integer"))
    if value < minimum:
        raise UsageError(f"{key} must be an integer >= {minimum}, got {value!r}")
    return value


def _parsed(value: Any, where: str) -> Any:
    """A zoo string (``"dict(...)"``) parsed; any other value as it is."""
    return parse_zoo_expr(value, where) if isinstance(value, str) else value


@dataclass(frozen=True)
class PPOConfig:
    """One env id's training block and the ``mobrob:`` keys (see the module docstring).

    The zoo's strings are parsed on construction: ``policy_kwargs`` holds torch classes
    (``activation_fn=torch.nn.Tanh``), ``normalize`` a bool or a mapping.
    """

    env_id: str
    n_timesteps: int  # total env steps [steps]
    n_envs: int = 1  # parallel envs [-] (the zoo's default)
    policy: str = "MlpPolicy"
    hyperparams: Mapping[str, Any] = field(default_factory=dict)  # PPO keyword arguments
    policy_kwargs: Mapping[str, Any] = field(default_factory=dict)
    normalize: bool | Mapping[str, Any] = False  # VecNormalize on/off or its arguments
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)  # gym.make keyword arguments
    monitor_kwargs: Mapping[str, Any] = field(default_factory=dict)  # Monitor arguments
    env_wrapper: Any = None  # zoo form: class path, {path: kwargs}, or a list of them
    vec_env_wrapper: Any = None  # the same, VecEnvWrapper classes
    callback: Any = None  # the same, BaseCallback classes
    frame_stack: int | None = None  # VecFrameStack of this many observations [-]
    # mobrob train's own keys (the ``mobrob:`` section)
    eval_suite: str | None = None  # benchmark suite YAML with the held-out tracks
    eval_freq: int = 0  # evaluate every this many env steps [steps]; 0: never
    eval_episodes: int | None = None  # episodes per suite cell during training [-]
    checkpoint_freq: int = 0  # checkpoint every this many env steps [steps]; 0: at the end
    keep_checkpoints: int = 5  # newest checkpoints kept [-]
    seed: int = 0  # seeds torch, numpy and the envs [-]
    vec_env: str = "dummy"  # "dummy" or "subproc" (a process per env; agents.vec)
    max_episode_steps: int | None = None  # a TimeLimit on top of the env's own [steps]
    # observation fields the policy sees as 0 (the belief ablation, agents.belief_ablation)
    zero_obs_fields: tuple[str, ...] | None = None
    # the followers' safety stop on PPO's action (agents.safety_filter): true, a mapping of
    # baselines.safety.SafetyStopParams fields, or None/false (no filter)
    safety_stop: bool | Mapping[str, Any] | None = None
    # the model-selection rule of the held-out evaluation (agents.selection.SELECT_RULES)
    select_by: str = "success_xte"

    def __post_init__(self) -> None:
        if not isinstance(self.env_id, str) or not self.env_id:
            raise UsageError(f"env id must be a non-empty string, got {self.env_id!r}")
        where = self.env_id
        steps = self.n_timesteps
        if isinstance(steps, float) and steps.is_integer():  # !!float 1e6, as the zoo's int()
            object.__setattr__(self, "n_timesteps", int(steps))
        _check_int(f"{where}: n_timesteps [steps]", self.n_timesteps, 1)
        _check_int(f"{where}: n_envs", self.n_envs, 1)
        _check_int(f"{where}: mobrob.eval_freq [steps]", self.eval_freq, 0)
        _check_int(f"{where}: mobrob.checkpoint_freq [steps]", self.checkpoint_freq, 0)
        _check_int(f"{where}: mobrob.keep_checkpoints", self.keep_checkpoints, 1)
        _check_int(f"{where}: mobrob.seed", self.seed, 0)
        if self.zero_obs_fields is not None:
            names = self.zero_obs_fields
            if isinstance(names, str) or not all(isinstance(n, str) for n in names or ()):
                raise UsageError(
                    f"{where}: mobrob.zero_obs_fields must be a list of observation field "
                    f"names (e.g. [loc_std, ess_fraction]), got {names!r}"
                )
            object.__setattr__(self, "zero_obs_fields", tuple(names))
        if self.safety_stop is not None:
            from agents.safety_filter import safety_params

            safety_params(self.safety_stop, f"{where}: mobrob.safety_stop")  # validates
            if isinstance(self.safety_stop, Mapping):
                object.__setattr__(self, "safety_stop", dict(self.safety_stop))
        from agents.selection import check_select_by

        try:
            check_select_by(self.select_by, f"{where}: mobrob.select_by")
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        if self.eval_episodes is not None:
            _check_int(f"{where}: mobrob.eval_episodes", self.eval_episodes, 1)
        if self.max_episode_steps is not None:
            _check_int(f"{where}: mobrob.max_episode_steps [steps]", self.max_episode_steps, 1)
        if self.frame_stack is not None:
            _check_int(f"{where}: frame_stack", self.frame_stack, 1)
        if self.policy not in POLICIES:
            raise UsageError(
                f"{where}: policy must be one of {', '.join(POLICIES)} (mobrob train takes "
                f"no custom policy class), got {self.policy!r}"
            )
        if self.vec_env not in VEC_ENVS:
            raise UsageError(
                f"{where}: mobrob.vec_env must be one of {', '.join(VEC_ENVS)}, "
                f"got {self.vec_env!r}"
            )
        if self.eval_freq > 0 and not self.eval_suite:
            raise UsageError(f"{where}: mobrob.eval_freq > 0 needs mobrob.eval_suite")
        # frame_stack is not among them: the model carries it (agents.policies.FrameStackPolicy)
        changed = [k for k in ("env_wrapper", "vec_env_wrapper")
                   if getattr(self, k) is not None]  # fmt: skip
        if changed == ["env_wrapper"] and self._training_only_wrappers():
            changed = []  # they change only how training episodes are reset
        if self.eval_freq > 0 and changed:
            raise UsageError(
                f"{where}: the held-out evaluation (mobrob.eval_freq > 0) runs the bare env, "
                f"which {', '.join(changed)} changes; set mobrob.eval_freq: 0"
            )
        normalize = _parsed(self.normalize, f"{where}: normalize")
        if not isinstance(normalize, bool | Mapping):
            raise UsageError(
                f"{where}: normalize must be true/false, a mapping or a zoo string "
                f'"dict(norm_obs=True, ...)", got {self.normalize!r}'
            )
        object.__setattr__(self, "normalize", normalize if isinstance(normalize, bool)
                           else dict(normalize))  # fmt: skip
        pk = build_policy_kwargs(_parsed(self.policy_kwargs, f"{where}: policy_kwargs"), where)
        object.__setattr__(self, "policy_kwargs", pk)
        mk = _parsed(self.monitor_kwargs, f"{where}: monitor_kwargs")
        if not isinstance(mk, Mapping):
            raise UsageError(f"{where}: monitor_kwargs must be a mapping, got {mk!r}")
        object.__setattr__(self, "monitor_kwargs", dict(mk))
        if not isinstance(self.env_kwargs, Mapping):
            raise UsageError(f"{where}: env_kwargs must be a mapping, got {self.env_kwargs!r}")
        self.normalize_kwargs()  # validates
        self.env_wrappers()
        self.vec_env_wrappers()
        self.build_callbacks()
        _check_hyperparams(self.hyperparams, where)

    def normalize_kwargs(self) -> dict[str, Any] | None:
        """VecNormalize keyword arguments (gamma: PPO's, as in the zoo), or None when off."""
        if self.normalize is False:
            return None
        from stable_baselines3.common.vec_env import VecNormalize

        kwargs = {} if self.normalize is True else dict(self.normalize)
        valid = set(inspect.signature(VecNormalize.__init__).parameters) - {
            "self",
            "venv",
            "training",
        }
        for key in kwargs:
            if key not in valid:
                raise UsageError(
                    f"{self.env_id}: unknown normalize key {key!r}" + closest_key_hint(key, valid)
                )
        kwargs.setdefault("gamma", self.hyperparams.get("gamma", 0.99))
        return kwargs

    def _training_only_wrappers(self) -> bool:
        """Whether every ``env_wrapper`` class says ``training_only = True``: it changes only
        the training episodes' reset (e.g. the track), not what the policy sees or does."""
        import gymnasium as gym

        specs = wrapper_specs(self.env_wrapper, f"{self.env_id}: env_wrapper")
        return bool(specs) and all(
            getattr(import_class(n, gym.Wrapper, f"{self.env_id}: env_wrapper"),
                    "training_only", False) is True
            for n, _ in specs
        )  # fmt: skip

    def safety_params(self) -> Any:
        """The ``mobrob.safety_stop`` as :class:`baselines.safety.SafetyStopParams` (None:
        no filter)."""
        from agents.safety_filter import safety_params

        return safety_params(self.safety_stop, f"{self.env_id}: mobrob.safety_stop")

    def env_wrappers(self) -> EnvWrappers | None:
        """The ``env_wrapper`` entries as one picklable callable (None: none)."""
        import gymnasium as gym

        specs = wrapper_specs(self.env_wrapper, f"{self.env_id}: env_wrapper")
        for name, _ in specs:
            import_class(name, gym.Wrapper, f"{self.env_id}: env_wrapper")
        return EnvWrappers(tuple(specs)) if specs else None

    def vec_env_wrappers(self) -> list[tuple[type, dict[str, Any]]]:
        from stable_baselines3.common.vec_env import VecEnvWrapper

        where = f"{self.env_id}: vec_env_wrapper"
        specs = wrapper_specs(self.vec_env_wrapper, where)
        return [(import_class(n, VecEnvWrapper, where), kw) for n, kw in specs]

    def build_callbacks(self) -> list[Any]:
        """New instances of the ``callback`` entries."""
        from stable_baselines3.common.callbacks import BaseCallback

        where = f"{self.env_id}: callback"
        specs = wrapper_specs(self.callback, where)
        out = []
        for name, kwargs in specs:
            cls = import_class(name, BaseCallback, where)
            try:
                out.append(cls(**kwargs))
            except TypeError as exc:
                raise UsageError(f"{where}: {name}({kwargs}) failed: {exc}") from None
        return out

    def replace(self, **changes: Any) -> PPOConfig:
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class EnvWrappers:
    """The ``env_wrapper`` classes applied in order (picklable: names, imported on use)."""

    specs: tuple[tuple[str, dict[str, Any]], ...]

    def __call__(self, env: Any) -> Any:
        import gymnasium as gym

        for name, kwargs in self.specs:
            env = import_class(name, gym.Wrapper, "env_wrapper")(env, **kwargs)
        return env


def _check_hyperparams(hyper: Mapping[str, Any], where: str) -> None:
    params = _ppo_params()
    for key, value in hyper.items():
        if key in OWN_KEYS:
            raise UsageError(
                f"{where}: {key!r} is mobrob train's own key, not a PPO argument: move it to "
                f"the top-level {MOBROB_SECTION!r} section (the zoo passes every key of an "
                "env block to PPO)"
            )
        if key not in params:
            raise UsageError(
                f"{where}: unknown PPO hyperparameter {key!r}"
                + closest_key_hint(key, set(params) | set(ZOO_KEYS))
            )
        default = params[key].default
        if key in _SCHEDULABLE and isinstance(value, str) and value.startswith("lin_"):
            try:
                float(value[4:])
            except ValueError:
                raise UsageError(
                    f"{where}: {key} schedule must be 'lin_<float>', got {value!r}"
                ) from None
            continue
        if isinstance(default, bool) or default is None or callable(default):
            continue
        if isinstance(default, int):
            if isinstance(value, bool) or not isinstance(value, int):
                raise UsageError(f"{where}: " + _number_hint(key, value, "an integer"))
        elif isinstance(default, float) and (
            isinstance(value, bool) or not isinstance(value, int | float)
        ):
            raise UsageError(f"{where}: " + _number_hint(key, value, "a number"))


def _activation(act: Any, where: str) -> type:
    import torch.nn

    if isinstance(act, type) and issubclass(act, torch.nn.Module):
        return act
    if not isinstance(act, str):
        raise UsageError(
            f"{where}: policy_kwargs.activation_fn must be nn.<Name> or a name "
            f"({', '.join(ACTIVATIONS)}), got {act!r}"
        )
    name = act.lower().removeprefix("torch.nn.").removeprefix("th.nn.").removeprefix("nn.")
    lookup = dict(ACTIVATIONS) | {v.lower(): v for v in ACTIVATIONS.values()}
    if name not in lookup:
        raise UsageError(
            f"{where}: unknown activation_fn {act!r}" + closest_key_hint(name, ACTIVATIONS)
        )
    return getattr(torch.nn, lookup[name])


def build_policy_kwargs(data: Mapping[str, Any], where: str = "") -> dict[str, Any]:
    """SB3 ``policy_kwargs``: ``net_arch`` checked, ``activation_fn`` a ``torch.nn`` class
    (given as one, e.g. from ``"dict(activation_fn=nn.Tanh)"``, or by name: ``tanh``)."""
    if not isinstance(data, Mapping):
        raise UsageError(f"{where}: policy_kwargs must be a mapping, got {data!r}")
    out = dict(data)
    arch = out.get("net_arch")
    if arch is not None:
        ok_list = isinstance(arch, list) and all(isinstance(n, int) and n > 0 for n in arch)
        ok_dict = (
            isinstance(arch, Mapping)
            and set(arch) <= {"pi", "vf"}
            and all(
                isinstance(v, list) and all(isinstance(n, int) and n > 0 for n in v)
                for v in arch.values()
            )
        )
        if not (ok_list or ok_dict):
            raise UsageError(
                f"{where}: policy_kwargs.net_arch must be a list of positive "
                f"layer sizes or {{pi: [...], vf: [...]}}, got {arch!r}"
            )
        out["net_arch"] = dict(arch) if ok_dict else list(arch)
    if out.get("activation_fn") is not None:
        out["activation_fn"] = _activation(out["activation_fn"], where)
    return out


def _linear_schedule(initial: float) -> Callable[[float], float]:
    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def build_ppo_kwargs(config: PPOConfig) -> dict[str, Any]:
    """PPO keyword arguments: hyperparameters with ``lin_X`` schedules made callables."""
    out: dict[str, Any] = {}
    for key, value in config.hyperparams.items():
        if key in _SCHEDULABLE and isinstance(value, str) and value.startswith("lin_"):
            out[key] = _linear_schedule(float(value[4:]))
        else:
            out[key] = value
    out["policy_kwargs"] = dict(config.policy_kwargs)
    if config.zero_obs_fields:
        from agents.belief_ablation import zeroing_policy_kwargs

        out["policy_kwargs"] = zeroing_policy_kwargs(config, out["policy_kwargs"])
    return out


def ppo_config_from_mapping(
    env_id: str, block: Mapping[str, Any] | None, own: Mapping[str, Any] | None = None
) -> PPOConfig:
    """A :class:`PPOConfig` from one zoo block and the ``mobrob:`` keys that apply to it."""
    block = dict(block or {})
    if block.get("vec_env") == "sharded" or block.get("vec_workers") is not None:
        raise UsageError(
            f"{env_id}: vec_env sharded and vec_workers were removed (ShardedVecEnv was no "
            "faster than DummyVecEnv, BENCHMARKS.md); use vec_env: dummy, and Ray for more "
            "runs at once (mobrob train --seeds ... --ray)"
        )
    block.pop("vec_workers", None)  # run folders written before the removal: vec_workers: null
    if "n_timesteps" not in block:
        raise UsageError(f"{env_id}: n_timesteps is required (total env steps, e.g. 1_000_000)")
    zoo = {k: block.pop(k) for k in list(block) if k in ZOO_KEYS}
    own = dict(own or {})
    for key in own:
        if key not in OWN_KEYS:
            raise UsageError(
                f"unknown key {key!r} in the {MOBROB_SECTION!r} section"
                + closest_key_hint(key, OWN_KEYS)
            )
    return PPOConfig(env_id=env_id, hyperparams=block, **zoo, **own)


def env_ids_in(path: str | Path) -> list[str]:
    """The env-id blocks of a config file (the ``mobrob:`` section and ``default`` left out)."""
    return [k for k in load_yaml(path) if k != MOBROB_SECTION and k not in _ZOO_SECTIONS]


def load_ppo_config(path: str | Path, env_id: str | None = None) -> PPOConfig:
    """The block of ``env_id`` in the zoo file at ``path`` (the only one if None; the
    ``default`` block for an id without its own, as in the zoo) with its ``mobrob:`` keys."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"PPO config not found: {path} (see configs/ppo/)")
    data = load_yaml(path)
    section = data.pop(MOBROB_SECTION, None) or {}
    if not isinstance(section, Mapping):
        raise UsageError(f"{path}: the {MOBROB_SECTION!r} section must be a mapping")
    ids = [k for k in data if k not in _ZOO_SECTIONS]
    if env_id is None:
        if len(ids) != 1:
            listed = f"several env ids ({', '.join(ids)})" if ids else "only a default block"
            raise UsageError(f"{path} has {listed}; pick one with --env-id")
        env_id = ids[0]
    if env_id in data:
        block = data[env_id]
    elif "default" in data:
        block = data["default"]
    else:
        raise UsageError(
            f"{path} has no block for env id {env_id!r} (and no 'default' block)"
            + closest_key_hint(env_id, data)
        )
    own = {k: v for k, v in section.items() if k not in data}
    per_id = section.get(env_id) or {}
    if not isinstance(per_id, Mapping):
        raise UsageError(f"{path}: {MOBROB_SECTION}.{env_id} must be a mapping of its keys")
    try:
        return ppo_config_from_mapping(env_id, block, {**own, **per_id})
    except UsageError as exc:
        raise UsageError(f"{path}: {exc}") from None


def ppo_config_to_yaml(config: PPOConfig) -> str:
    """The resolved config as a zoo file with its ``mobrob:`` section (a valid config)."""
    block: dict[str, Any] = {
        "n_envs": config.n_envs,
        "n_timesteps": config.n_timesteps,
        "policy": config.policy,
        **dict(config.hyperparams),
    }
    if config.policy_kwargs:
        block["policy_kwargs"] = zoo_expr(dict(config.policy_kwargs))
    block["normalize"] = (
        config.normalize if isinstance(config.normalize, bool) else zoo_expr(config.normalize)
    )
    block["env_kwargs"] = dict(config.env_kwargs)
    if config.monitor_kwargs:
        block["monitor_kwargs"] = zoo_expr(dict(config.monitor_kwargs))
    for key in ("env_wrapper", "vec_env_wrapper", "callback", "frame_stack"):
        if getattr(config, key) is not None:
            block[key] = getattr(config, key)
    own = {key: getattr(config, key) for key in OWN_KEYS if getattr(config, key) is not None}
    return yaml.safe_dump(to_dict({config.env_id: block, MOBROB_SECTION: own}), sort_keys=False)

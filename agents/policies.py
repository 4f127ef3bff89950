"""Agents: a classical baseline by name or a saved PPO model, behind one ``predict``.

``load_agent("pid")`` gives a baseline from :mod:`baselines`; ``load_agent("runs/x/model.zip")``
(or a run folder, which means its ``best_model.zip``, else ``model.zip``) gives a PPO policy
whose observations are normalised with the VecNormalize statistics saved beside the model
(``<stem>_vecnormalize.pkl``, else ``vecnormalize.pkl`` in the same folder, else the zoo's
``<stem>/vecnormalize.pkl``). Either way
``agent.policy_for(env)`` returns an object with stable-baselines3's
``predict(obs, state, episode_start, deterministic) -> (action, state)``, batch-capable, after
checking that the model was trained for this env's observation and action spaces. A PPO
model trained with ``mobrob.safety_stop`` acts through the same safety stop as the
followers (:mod:`agents.safety_filter`; the model's .zip carries the switch).

A model trained with ``frame_stack: N`` (SB3's ``VecFrameStack`` under VecNormalize, see
:mod:`agents.train`) carries N too (``model.mobrob_frame_stack``, saved in every .zip; else
the ``frame_stack`` of the run's ``config.yaml``), and its predictor stacks the bare env's
observations as training did (:class:`FrameStackPolicy`, SB3's own
``StackedObservations``): the last N observations concatenated along the last axis, oldest
first, zeros before an episode's first, then normalised with the saved statistics of the
stacked observation. So ``mobrob eval``/``compare``, the Ray fan-out and the training's own
validation run it on the bare env, as any other model.
"""

from __future__ import annotations

import difflib
import pickle
import zipfile
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np
from gymnasium import spaces

from agents.errors import UsageError

#: the attribute of the PPO object that carries ``frame_stack`` into every saved .zip
FRAME_STACK_ATTR = "mobrob_frame_stack"

__all__ = [
    "FRAME_STACK_ATTR",
    "Agent",
    "BaselineAgent",
    "FrameStackPolicy",
    "PPOAgent",
    "Predictor",
    "baseline_names",
    "check_spaces",
    "frame_stack_of",
    "load_agent",
    "vecnormalize_path",
]


class Predictor(Protocol):
    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]: ...


def baseline_names() -> tuple[str, ...]:
    """The classical followers' names, tuned and ``<name>:untuned`` (empty if the baselines
    package is not there)."""
    try:
        from baselines import BASELINE_NAMES
    except ImportError:
        return ()
    return tuple(BASELINE_NAMES)


class Agent:
    """Something that can act in an env: ``policy_for(env)`` gives its predictor there."""

    name: str
    kind: str  # "baseline" or "ppo"
    run_dir: Path | None = None  # the training run, for the learning curve

    def policy_for(self, env: Any) -> Predictor:
        raise NotImplementedError

    def applies_to(self, env: Any) -> bool:
        """Whether this agent can drive ``env``'s vehicle at all (else the cell is skipped)."""
        return True


class BaselineAgent(Agent):
    """A classical follower from :func:`baselines.make_controller`."""

    kind = "baseline"

    def __init__(self, name: str) -> None:
        self.name = name

    def policy_for(self, env: Any) -> Predictor:
        from baselines import make_controller

        return make_controller(self.name, env)

    def applies_to(self, env: Any) -> bool:
        import mobrob_gym
        from baselines import applies_to

        return bool(applies_to(self.name, mobrob_gym.describe(env).vehicle))


def _space_text(space: spaces.Space) -> str:
    if isinstance(space, spaces.Box):
        return f"Box(shape={space.shape})"
    return repr(space)


def _same_space(a: spaces.Space, b: spaces.Space) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, spaces.Box):
        return a.shape == b.shape and np.allclose(a.low, b.low) and np.allclose(a.high, b.high)
    if isinstance(a, spaces.Dict):
        return a.keys() == b.keys() and all(_same_space(a[k], b[k]) for k in a.keys())
    return a == b


def check_spaces(model: Any, env: Any, what: str) -> None:
    """Raise :class:`UsageError` unless ``model`` was trained for ``env``'s spaces."""
    for label in ("observation", "action"):
        m_space = getattr(model, f"{label}_space")
        e_space = getattr(env, f"{label}_space")
        if not _same_space(m_space, e_space):
            raise UsageError(
                f"{what} was trained for {label} space {_space_text(m_space)} but this env has "
                f"{_space_text(e_space)}; evaluate it on the env config it was trained on "
                "(see config.yaml in its run folder)"
            )


def vecnormalize_path(model_path: Path) -> Path | None:
    """The VecNormalize statistics saved beside ``model_path`` (``<stem>_vecnormalize.pkl``,
    ``vecnormalize.pkl``, or the zoo's ``<stem>/vecnormalize.pkl``), or None."""
    for candidate in (
        model_path.with_name(f"{model_path.stem}_vecnormalize.pkl"),
        model_path.with_name("vecnormalize.pkl"),
        model_path.with_name(model_path.stem) / "vecnormalize.pkl",  # rl_zoo3's layout
    ):
        if candidate.is_file():
            return candidate
    return None


class _NormalisedPolicy:
    """``model.predict`` on observations normalised by frozen VecNormalize statistics.

    A deterministic batch of ``Box`` observations for SB3's plain ``ActorCriticPolicy``
    (``MlpPolicy``) with a Gaussian action (PPO's default) takes a short path: the same
    normalisation, the same actor modules and the same clipping as ``model.predict``, so the
    same actions bit for bit (tested), without SB3's per-call overhead (the copy in
    ``normalize_obs``, ``set_training_mode`` on every module, the action distribution
    objects). That overhead was two thirds of a 64x64 policy's ``predict`` on one observation
    (1.05 ms against 0.36 ms, measured side by side), and the held-out evaluation during
    training calls it once per step.
    Anything else (stochastic actions, dict observations, other policies, an unbatched
    observation) goes through ``model.predict``.
    """

    def __init__(self, model: Any, vecnorm: Any | None) -> None:
        self.model = model
        self.vecnorm = vecnorm
        self._fast = _fast_actor(model)

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        if deterministic and state is None and self._fast is not None:
            actions = self._fast(observation, self.vecnorm)
            if actions is not None:
                return actions, None
        if self.vecnorm is not None and self.vecnorm.norm_obs:
            observation = self.vecnorm.normalize_obs(observation)
        return self.model.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )


def _fast_actor(model: Any) -> Any:
    """The short deterministic path of :class:`_NormalisedPolicy` for ``model``, or None
    where it does not apply (anything but SB3's ``ActorCriticPolicy`` with a ``Box``
    observation and a diagonal Gaussian ``Box`` action, unsquashed)."""
    try:
        import torch
        from stable_baselines3.common.distributions import DiagGaussianDistribution
        from stable_baselines3.common.policies import ActorCriticPolicy, BaseModel
        from stable_baselines3.common.running_mean_std import RunningMeanStd
    except ImportError:
        return None
    policy = getattr(model, "policy", None)
    if (
        type(policy) is not ActorCriticPolicy
        or not isinstance(policy.observation_space, spaces.Box)
        or not isinstance(policy.action_space, spaces.Box)
        or not isinstance(policy.action_dist, DiagGaussianDistribution)
        or policy.squash_output
    ):
        return None
    obs_shape = tuple(policy.observation_space.shape)
    act_shape = tuple(policy.action_space.shape)
    low, high = policy.action_space.low, policy.action_space.high
    device = policy.device  # a property that walks the parameters: once per predictor

    def act(observation: Any, vecnorm: Any | None) -> np.ndarray | None:
        if not isinstance(observation, np.ndarray) or observation.shape[1:] != obs_shape:
            return None  # unbatched or not an array: model.predict handles it
        if vecnorm is not None and vecnorm.norm_obs:
            if not isinstance(vecnorm.obs_rms, RunningMeanStd):
                return None
            # VecNormalize.normalize_obs without its deepcopy (the same arithmetic)
            observation = vecnorm._normalize_obs(observation, vecnorm.obs_rms).astype(np.float32)
        if policy.training:
            policy.set_training_mode(False)  # as model.predict does
        with torch.no_grad():
            obs = torch.as_tensor(observation, device=device)
            features = BaseModel.extract_features(policy, obs, policy.pi_features_extractor)
            mean = policy.action_net(policy.mlp_extractor.forward_actor(features))
        actions = mean.cpu().numpy().reshape((-1, *act_shape))
        return np.clip(actions, low, high)

    return act


def frame_stack_of(model: Any, run_dir: Path | None = None) -> int | None:
    """The ``frame_stack`` a PPO model was trained with: ``model.mobrob_frame_stack`` (saved
    in its .zip by :func:`agents.train.train`), else the ``frame_stack`` of a block of
    ``run_dir/config.yaml``, else None (no stacking). Anything but None or an int >= 1
    raises :class:`UsageError`."""
    where = f"{FRAME_STACK_ATTR} of the model"
    if FRAME_STACK_ATTR in getattr(model, "__dict__", {}):
        value = getattr(model, FRAME_STACK_ATTR)
    else:
        value = None
        cfg = Path(run_dir) / "config.yaml" if run_dir is not None else None
        if cfg is not None and cfg.is_file():
            from mobrob_gym.config import load_yaml

            where = f"frame_stack of {cfg}"
            blocks = [b for k, b in load_yaml(cfg).items() if k != "mobrob" and isinstance(b, dict)]
            value = next((b["frame_stack"] for b in blocks if "frame_stack" in b), None)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise UsageError(f"{where} must be an integer >= 1 or null, got {value!r}")
    return value


class FrameStackPolicy:
    """``inner.predict`` on the last ``n_stack`` observations, stacked as ``VecFrameStack``
    stacks them in training (SB3's ``StackedObservations``, so the same layout bit for bit):
    concatenated along the last axis, oldest first; where ``episode_start`` is set (and at
    the first call) the stack restarts from zeros with that observation last.

    Args:
        inner: a predictor on stacked observations (normalising them, as VecNormalize sits on
            top of VecFrameStack in training).
        n_stack: the number of observations stacked [-].
        observation_space: the bare env's ``Box`` observation space.
    """

    def __init__(self, inner: Any, n_stack: int, observation_space: spaces.Space) -> None:
        from stable_baselines3.common.vec_env.stacked_observations import StackedObservations

        if not isinstance(observation_space, spaces.Box):
            raise UsageError(f"frame_stack needs a Box observation space, got {observation_space}")
        self.inner = inner
        self.n_stack = int(n_stack)
        self.observation_space = observation_space
        self._make = StackedObservations
        self._stack: Any = None
        one = StackedObservations(1, self.n_stack, observation_space)
        self.stacked_space = one.stacked_observation_space  # what the model was trained on

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=self.observation_space.dtype)
        single = obs.shape == self.observation_space.shape
        if single:
            obs = obs[None]
        n = obs.shape[0]
        starts = (np.zeros(n, dtype=bool) if episode_start is None
                  else np.asarray(episode_start, dtype=bool).reshape(n))  # fmt: skip
        if self._stack is None or self._stack.stacked_obs.shape[0] != n:
            self._stack = self._make(n, self.n_stack, self.observation_space)
            starts[:] = True
        if starts.all():
            stacked = self._stack.reset(obs)
        else:
            # VecFrameStack's step: roll, restart the envs whose episode starts; the terminal
            # observation it rewrites in the infos is not used here (it warns without one)
            infos = [{"terminal_observation": o} if s else {}
                     for o, s in zip(obs, starts, strict=True)]  # fmt: skip
            stacked, _ = self._stack.update(obs, starts, infos)
        actions, state = self.inner.predict(
            stacked.copy(), state=state, episode_start=episode_start, deterministic=deterministic
        )
        return (actions[0] if single else actions), state


class PPOAgent(Agent):
    """A stable-baselines3 PPO policy (a saved .zip, or a live model during training)."""

    kind = "ppo"

    def __init__(
        self,
        model: Any,
        vecnorm: Any | None,
        name: str,
        run_dir: Path | None = None,
        path: Path | None = None,
    ) -> None:
        from agents.safety_filter import forward_only, safety_params, safety_value_of

        self.model = model
        self.vecnorm = vecnorm
        self.name = name
        self.run_dir = run_dir
        self.path = path
        # the followers' safety stop the model was trained with (agents.safety_filter)
        value, where = safety_value_of(model, run_dir)
        self.safety = safety_params(value, where)
        self.forward = self.safety is not None and forward_only(value, where)
        self.frame_stack = frame_stack_of(model, run_dir)  # VecFrameStack in training

    @classmethod
    def load(cls, path: str | Path, device: str = "cpu", n_threads: int | None = 1) -> PPOAgent:
        """Load a model (.zip or run folder) and the VecNormalize statistics beside it.

        ``n_threads`` sets ``torch.set_num_threads`` (process-wide; None leaves it): a small
        MLP evaluated one step at a time runs fastest on one thread, and on a loaded 2-core
        machine torch's default thread pool made each forward pass ~7 ms instead of ~50 us.
        """
        path = Path(path)
        if path.is_dir():
            for candidate in ("best_model.zip", "model.zip"):
                if (path / candidate).is_file():
                    path = path / candidate
                    break
            else:
                raise FileNotFoundError(f"no best_model.zip or model.zip in {path}")
        if not path.is_file():
            raise FileNotFoundError(f"model file not found: {path}")
        if not zipfile.is_zipfile(path):
            raise UsageError(f"{path} is not a stable-baselines3 model (not a .zip archive)")
        import torch
        from stable_baselines3 import PPO

        if n_threads is not None:
            torch.set_num_threads(n_threads)

        try:
            model = PPO.load(path, device=device)
        except (ValueError, KeyError, zipfile.BadZipFile) as exc:
            raise UsageError(f"cannot load {path} as a PPO model: {exc}") from exc
        vecnorm = None
        vn_path = vecnormalize_path(path)
        if vn_path is not None:
            with vn_path.open("rb") as fh:
                vecnorm = pickle.load(fh)
            vecnorm.training = False
            vecnorm.norm_reward = False
        run_dir = path.parent.parent if path.parent.name == "checkpoints" else path.parent
        name = f"ppo:{run_dir.name}/{path.stem}"
        return cls(model, vecnorm, name, run_dir=run_dir, path=path)

    def policy_for(self, env: Any) -> Predictor:
        policy: Predictor = _NormalisedPolicy(self.model, self.vecnorm)
        seen: Any = env
        if self.frame_stack is not None:  # the stack, then VecNormalize: as in training
            policy = FrameStackPolicy(policy, self.frame_stack, env.observation_space)
            seen = SimpleNamespace(
                observation_space=policy.stacked_space, action_space=env.action_space
            )
        check_spaces(self.model, seen, f"model {self.path or self.name}")
        if self.safety is not None:
            import mobrob_gym
            from agents.safety_filter import SafetyStopPolicy, safety_stop_for

            stop = safety_stop_for(self.safety, env)
            layout = mobrob_gym.describe(env).layout
            policy = SafetyStopPolicy(policy, stop, layout, self.forward)
        return policy


def load_agent(spec: str, device: str = "cpu", n_threads: int | None = 1) -> Agent:
    """A baseline name, a PPO model path (.zip) or a run folder -> :class:`Agent`."""
    names = baseline_names()
    if spec in names:
        return BaselineAgent(spec)
    path = Path(spec)
    if spec.endswith(".zip") or path.is_dir() or path.exists():
        return PPOAgent.load(path, device=device, n_threads=n_threads)
    close = difflib.get_close_matches(spec, names, n=1, cutoff=0.0)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    listed = ", ".join(names) if names else "none installed"
    raise UsageError(
        f"unknown agent {spec!r}{hint} (baselines: {listed}; or a path to a PPO "
        "model .zip or a run folder)"
    )

"""Start PPO from a cloned classical follower: the ``BehaviourCloningInit`` callback.

PPO from scratch finds driving late or never on the steered vehicles (docs/agents_v1.md: the
Ackermann car with the safety stop learned to stand in 1M steps), while the tuned followers of
:mod:`baselines` drive the same v1 observation from the first step. This callback runs once,
before a new run's first rollout (not on ``--resume``), and fits the new policy to a follower
(the *teacher*), so PPO starts from a driving policy and improves on it. It is a zoo callback
entry (rl-baselines3-zoo reads the same key)::

    callback:
      - agents.bc_init.BehaviourCloningInit:
          teacher: pure_pursuit   # a baselines name (BASELINE_NAMES), tuned for the vehicle
          steps: 40_000           # teacher-driven env steps per round, all envs together
          noise: 0.3              # [-] std of the noise on the executed action
          epochs: 20              # passes over the data per fit

What it does, and why:

1. **Rollouts on the run's own VecEnv** (``model.get_env()``): the training track mix
   (``agents.train_tracks.TrainingTrackMix``), the episode settings and the safety filter
   (``agents.safety_filter.SafetyStopVecEnv``) are those PPO trains on, and the validation and
   benchmark tracks never enter (the run's envs only draw training tracks). VecNormalize's
   observation and return statistics keep updating on these steps, so PPO starts with
   statistics of driving states instead of those of the first reset alone.
2. **DART-style noise** (Laskey et al. 2017, "DART: Noise Injection for Robust Imitation
   Learning"): the executed action is the label plus noise, ``noise`` [-] std in the action
   space's units, correlated in time as an AR(1) process (``noise_correlation`` per control
   step: white noise at 20 Hz is mostly filtered out by the motors and the steering, so the
   vehicle would hardly leave the teacher's line); the label is the teacher's clean action
   at the state reached. The student so sees the states a slightly wrong policy reaches and
   the teacher's way back. ``dagger_rounds`` > 0 adds DAgger rounds (Ross et al. 2011): the
   fitted student drives (its mean action plus the same noise), the teacher labels, the data
   are pooled and the fit is redone.
3. **Labels in PPO's action space**: the teacher is built with its own safety stop off (its
   ``safety`` parameters disabled), because PPO's safety filter applies the same stop after
   the policy, in training and in every evaluation; so the label is the teacher's action
   *before* the stop, and the executed one passes the stop once, in the VecEnv. With
   ``mobrob.safety_stop: {forward_only: true}`` the filter maps the policy's speed action
   ``a`` to ``(a + 1) / 2``; the label is the inverse ``2 u - 1`` of the teacher's speed
   command ``u`` (a reverse command becomes -1, standstill).
4. **The fit**: the policy's mean action (``action_net`` through the actor's MLP) by mean
   squared error on the observations normalised with VecNormalize's final statistics (what
   PPO feeds the policy next), and the value head on discounted returns of the normalised
   rewards (``gamma`` of the run; a truncated episode and the unfinished end of each env's
   rollout bootstrap with the value net itself, refitted ``value_iterations`` times), so that
   PPO's first advantages are those of the cloned policy rather than of a random critic,
   which would push the actor away from what it cloned. ``log_std`` sets the policy's
   exploration std (default: ``log(noise)``, the spread the data were gathered with).
5. **Determinism**: the noise and the minibatch order come from a
   ``numpy.random.Generator`` seeded by the run seed (``model.seed``) and ``seed_offset``;
   torch's fit is then deterministic on the CPU.

After the fit the envs are reset, and PPO starts its first rollout on fresh episodes. The
teacher's env steps are not counted in ``model.num_timesteps`` (nor in the step budget);
their number, the fit's losses and the teacher's success rate go to the logger
(``bc/*``, progress.csv) and to :attr:`BehaviourCloningInit.summary`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

from agents.errors import UsageError

__all__ = ["BehaviourCloningInit", "teacher_labels"]

_TAG = 0xBC1  # mixed into the run seed: the callback's own random stream [-]


def _check_int(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise UsageError(f"BehaviourCloningInit: {name} must be an integer >= {lo}, got {value!r}")
    return int(value)


def _check_float(name: str, value: Any, lo: float, hi: float, unit: str = "-") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise UsageError(f"BehaviourCloningInit: {name} must be a number [{unit}], got {value!r}")
    if not lo <= float(value) <= hi:
        raise UsageError(
            f"BehaviourCloningInit: {name} must be in [{lo}, {hi}] [{unit}], got {value!r}"
        )
    return float(value)


def teacher_labels(teacher_actions: np.ndarray, forward: bool) -> np.ndarray:
    """The teacher's actions ``(n, 2)`` in [-1, 1] as PPO actions: with ``forward`` (the
    safety filter's ``forward_only``) the speed column inverted from ``(a + 1) / 2`` to
    ``2 u - 1`` and clipped to [-1, 1] (a reverse command is standstill, -1)."""
    act = np.clip(np.asarray(teacher_actions, dtype=np.float64).reshape(-1, 2), -1.0, 1.0)
    if forward:
        act[:, 0] = np.clip(2.0 * act[:, 0] - 1.0, -1.0, 1.0)
    return act


def _find(venv: Any, cls: type) -> Any:
    """The first wrapper of ``cls`` in the VecEnv chain of ``venv``, or None."""
    while venv is not None:
        if isinstance(venv, cls):
            return venv
        venv = getattr(venv, "venv", None)
    return None


class BehaviourCloningInit(BaseCallback):
    """Fit a new PPO policy to a classical follower before its first rollout (module
    docstring).

    Args:
        teacher: a baseline name (``baselines.BASELINE_NAMES``: ``pure_pursuit``, ``stanley``,
            ``pid:untuned``, ...), built with the vehicle's tuned parameters.
        steps: env steps per data round, all envs together [steps].
        noise: std of the noise on the executed action [-] (action-space units).
        noise_correlation: the noise's AR(1) coefficient per control step [-] in [0, 1).
        epochs: passes over the pooled data per fit.
        batch_size: minibatch size of the fit.
        learning_rate: Adam's step size of the fit.
        dagger_rounds: rounds driven by the student after the first fit.
        log_std: the policy's log std after the fit; None: ``log(noise)``.
        fit_value: also fit the value head.
        value_iterations: value fits, each on targets bootstrapped with the previous one.
        seed_offset: mixed into the run seed for the callback's Generator.
    """

    def __init__(
        self,
        teacher: str = "pure_pursuit",
        steps: int = 40_000,
        noise: float = 0.3,
        noise_correlation: float = 0.8,
        epochs: int = 20,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        dagger_rounds: int = 0,
        log_std: float | None = None,
        fit_value: bool = True,
        value_iterations: int = 2,
        seed_offset: int = 0,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        from baselines.registry import BASELINE_NAMES
        from mobrob_gym.config import closest_key_hint

        if str(teacher) not in BASELINE_NAMES:
            raise UsageError(
                f"BehaviourCloningInit: teacher: unknown baseline {teacher!r}"
                + closest_key_hint(str(teacher), BASELINE_NAMES)
            )
        self.teacher = str(teacher)
        self.steps = _check_int("steps", steps, 1)
        self.noise = _check_float("noise", noise, 0.0, 2.0)
        self.noise_correlation = _check_float("noise_correlation", noise_correlation, 0.0, 0.999)
        self.epochs = _check_int("epochs", epochs, 1)
        self.batch_size = _check_int("batch_size", batch_size, 1)
        self.learning_rate = _check_float("learning_rate", learning_rate, 1e-8, 1.0)
        self.dagger_rounds = _check_int("dagger_rounds", dagger_rounds, 0)
        if log_std is None and self.noise <= 0.0:
            raise UsageError("BehaviourCloningInit: log_std must be given when noise is 0")
        self.log_std = (
            math.log(self.noise) if log_std is None else _check_float("log_std", log_std, -20, 2)
        )
        if not isinstance(fit_value, bool):
            raise UsageError(
                f"BehaviourCloningInit: fit_value must be true or false, got {fit_value!r}"
            )
        self.fit_value = fit_value
        self.value_iterations = _check_int("value_iterations", value_iterations, 1)
        self.seed_offset = _check_int("seed_offset", seed_offset, 0)
        self.summary: dict[str, float] = {}

    # -- the callback ---------------------------------------------------------------------

    def _on_training_start(self) -> None:
        if self.model.num_timesteps > 0:
            return  # a resumed run keeps what it has learned
        self.run()

    def _on_step(self) -> bool:
        return True

    def run(self) -> dict[str, float]:
        """Collect, fit, reset the envs; returns (and keeps in :attr:`summary`) the figures."""
        from agents.safety_filter import SafetyStopVecEnv
        from baselines.registry import make_controller

        model = self.model
        venv = model.get_env()
        vecnorm = _find(venv, VecNormalize)
        if vecnorm is not None and vecnorm is not venv:
            raise UsageError(
                "BehaviourCloningInit: VecNormalize must be the outermost VecEnv wrapper "
                "(frame stacking or a vec_env_wrapper above it hides the raw observation "
                "from the teacher)"
            )
        if _find(venv, VecFrameStack) is not None:
            raise UsageError(
                "BehaviourCloningInit: the teacher reads one raw observation; frame_stack is "
                "not supported"
            )
        safety = _find(venv, SafetyStopVecEnv)
        forward = bool(safety.forward) if safety is not None else False
        try:
            teacher = make_controller(self.teacher, venv, safety={"enabled": False})
        except ValueError as exc:
            raise UsageError(f"BehaviourCloningInit: teacher {self.teacher!r}: {exc}") from None
        seed = 0 if model.seed is None else int(model.seed)
        rng = np.random.default_rng([seed, _TAG, self.seed_offset])
        data: list[dict[str, np.ndarray]] = []
        stats: dict[str, float] = {}
        for round_ in range(self.dagger_rounds + 1):
            batch = self._collect(venv, vecnorm, teacher, forward, rng, student=round_ > 0)
            data.append(batch)
            stats[f"success_round{round_}"] = batch["success_rate"]
            pooled = {k: np.concatenate([d[k] for d in data]) for k in ("obs", "label")}
            obs = self._normalise(vecnorm, pooled["obs"])
            stats["actor_mse"] = self._fit_actor(obs, pooled["label"], rng)
        if self.fit_value:
            stats["value_mse"] = self._fit_value(vecnorm, data, rng)
        with torch.no_grad():
            model.policy.log_std.fill_(self.log_std)
        self._restart(venv, vecnorm)
        stats["env_steps"] = float(sum(len(d["obs"]) for d in data))
        stats["episodes"] = float(sum(d["episodes"] for d in data))
        for key, value in stats.items():
            self.logger.record(f"bc/{key}", value)
        self.summary = stats
        return stats

    # -- data -----------------------------------------------------------------------------

    def _collect(
        self,
        venv: Any,
        vecnorm: VecNormalize | None,
        teacher: Any,
        forward: bool,
        rng: np.random.Generator,
        student: bool,
    ) -> dict[str, Any]:
        """One round of ``self.steps`` env steps: raw observations, labels, raw rewards,
        dones, and for a truncated episode its last raw observation (for the bootstrap)."""
        n = venv.num_envs
        T = max(1, -(-self.steps // n))  # steps per env
        raw = self._raw(vecnorm, self.model._last_obs)
        starts = np.ones(n, dtype=bool)
        teacher.reset()
        eps = np.zeros((n, 2))
        rho = self.noise_correlation
        shape = (T, n, *raw.shape[1:])
        obs_buf = np.zeros(shape, dtype=np.float32)
        labels = np.zeros((T, n, 2))
        rewards = np.zeros((T, n))
        dones = np.zeros((T, n), dtype=bool)
        trunc_obs: dict[tuple[int, int], np.ndarray] = {}
        successes = episodes = 0
        for t in range(T):
            obs_buf[t] = raw
            act, _ = teacher.predict(raw, episode_start=starts)
            label = teacher_labels(act, forward)
            labels[t] = label
            eps = rho * eps + math.sqrt(1.0 - rho * rho) * rng.normal(0.0, self.noise, (n, 2))
            eps[starts] = rng.normal(0.0, self.noise, (int(starts.sum()), 2))
            base = self._student_mean(vecnorm, raw) if student else label
            executed = np.clip(base + eps, -1.0, 1.0).astype(np.float32)
            obs, reward, done, infos = venv.step(executed)
            rewards[t] = vecnorm.get_original_reward() if vecnorm is not None else reward
            dones[t] = done
            raw = self._raw(vecnorm, obs)
            for i in np.flatnonzero(done):
                info = infos[i]
                episodes += 1
                successes += bool(info.get("is_success", False))
                if info.get("TimeLimit.truncated", False) and "terminal_observation" in info:
                    term = np.asarray(info["terminal_observation"], dtype=np.float32)
                    if vecnorm is not None:
                        term = vecnorm.unnormalize_obs(term)
                    trunc_obs[(t, int(i))] = term
            starts = np.asarray(done, dtype=bool)
        return {
            "obs": obs_buf.reshape((T * n, *raw.shape[1:])),
            "label": labels.reshape(T * n, 2),
            "rewards": rewards,
            "dones": dones,
            "trunc_obs": trunc_obs,
            "last_obs": raw.astype(np.float32),
            "episodes": episodes,
            "success_rate": successes / episodes if episodes else float("nan"),
        }

    @staticmethod
    def _raw(vecnorm: VecNormalize | None, obs: Any) -> np.ndarray:
        """The raw observations of the last step (``obs``: what the VecEnv returned)."""
        if vecnorm is not None:
            return np.asarray(vecnorm.get_original_obs(), dtype=np.float64)
        return np.asarray(obs, dtype=np.float64)

    @staticmethod
    def _normalise(vecnorm: VecNormalize | None, raw: np.ndarray) -> np.ndarray:
        if vecnorm is None:
            return np.asarray(raw, dtype=np.float32)
        return np.asarray(vecnorm.normalize_obs(np.asarray(raw, dtype=np.float32)), np.float32)

    def _student_mean(self, vecnorm: VecNormalize | None, raw: np.ndarray) -> np.ndarray:
        obs = torch.as_tensor(self._normalise(vecnorm, raw), device=self.model.device)
        with torch.no_grad():
            mean, _ = self._heads(obs)
        return mean.cpu().numpy().astype(np.float64)

    # -- fits -----------------------------------------------------------------------------

    def _heads(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The policy's mean action and value for normalised observations."""
        policy = self.model.policy
        features = policy.extract_features(obs)
        latent_pi, latent_vf = policy.mlp_extractor(features)
        return policy.action_net(latent_pi), policy.value_net(latent_vf).flatten()

    def _minibatches(self, n: int, rng: np.random.Generator):
        for _ in range(self.epochs):
            order = rng.permutation(n)
            for start in range(0, n, self.batch_size):
                yield order[start : start + self.batch_size]

    def _actor_params(self) -> list[torch.nn.Parameter]:
        policy = self.model.policy
        params = list(policy.mlp_extractor.policy_net.parameters())
        params += list(policy.action_net.parameters())
        if policy.share_features_extractor:
            params += list(policy.features_extractor.parameters())
        else:
            params += list(policy.pi_features_extractor.parameters())
        return params

    def _value_params(self) -> list[torch.nn.Parameter]:
        policy = self.model.policy
        return list(policy.mlp_extractor.value_net.parameters()) + list(
            policy.value_net.parameters()
        )

    def _fit_actor(self, obs: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> float:
        """Regress the mean action on the labels; returns the final full-data MSE."""
        device = self.model.device
        x = torch.as_tensor(obs, device=device)
        y = torch.as_tensor(labels, dtype=torch.float32, device=device)
        opt = torch.optim.Adam(self._actor_params(), lr=self.learning_rate)
        for idx in self._minibatches(len(x), rng):
            ii = torch.as_tensor(idx, device=device)
            mean, _ = self._heads(x[ii])
            loss = torch.mean((mean - y[ii]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        with torch.no_grad():
            return float(torch.mean((self._heads(x)[0] - y) ** 2))

    def _values(self, obs: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(obs, device=self.model.device)
        with torch.no_grad():
            return self._heads(x)[1].cpu().numpy().astype(np.float64)

    def _targets(self, vecnorm: VecNormalize | None, d: dict[str, Any]) -> np.ndarray:
        """Discounted returns ``(T * n,)`` of the normalised rewards of one round."""
        gamma = float(self.model.gamma)
        rewards = d["rewards"]
        if vecnorm is not None and vecnorm.norm_reward:
            rewards = vecnorm.normalize_reward(rewards)
        T, n = rewards.shape
        nxt = self._values(self._normalise(vecnorm, d["last_obs"]))  # the unfinished ends
        keys = sorted(d["trunc_obs"])
        trunc: dict[int, list[tuple[int, float]]] = {}
        if keys:
            terms = np.stack([d["trunc_obs"][k] for k in keys])
            for (t, i), v in zip(keys, self._values(self._normalise(vecnorm, terms)), strict=True):
                trunc.setdefault(t, []).append((i, float(v)))
        out = np.zeros((T, n))
        for t in range(T - 1, -1, -1):
            boot = np.where(d["dones"][t], 0.0, nxt)
            for i, v in trunc.get(t, ()):
                boot[i] = v  # a truncated episode: the value of its last observation
            out[t] = rewards[t] + gamma * boot
            nxt = out[t]
        return out.reshape(T * n)

    def _fit_value(self, vecnorm: VecNormalize | None, data: list[dict], rng) -> float:
        """Fit the value head ``value_iterations`` times on bootstrapped returns."""
        device = self.model.device
        obs = self._normalise(vecnorm, np.concatenate([d["obs"] for d in data]))
        x = torch.as_tensor(obs, device=device)
        loss_value = float("nan")
        for _ in range(self.value_iterations):
            y_np = np.concatenate([self._targets(vecnorm, d) for d in data])
            y = torch.as_tensor(y_np, dtype=torch.float32, device=device)
            opt = torch.optim.Adam(self._value_params(), lr=self.learning_rate)
            for idx in self._minibatches(len(x), rng):
                ii = torch.as_tensor(idx, device=device)
                loss = torch.mean((self._heads(x[ii])[1] - y[ii]) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
            with torch.no_grad():
                loss_value = float(torch.mean((self._heads(x)[1] - y) ** 2))
        return loss_value

    # -- hand back to PPO -----------------------------------------------------------------

    def _restart(self, venv: Any, vecnorm: VecNormalize | None) -> None:
        """Fresh episodes for PPO's first rollout (what ``_setup_learn`` left, redone)."""
        model = self.model
        model._last_obs = venv.reset()
        model._last_episode_starts = np.ones((venv.num_envs,), dtype=bool)
        if vecnorm is not None:
            model._last_original_obs = vecnorm.get_original_obs()

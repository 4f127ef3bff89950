"""Train PPO (stable-baselines3) from a zoo-format config into a run folder; resume it.

Run folder (``runs/<name>/``)::

    config.yaml                  the resolved config (a valid zoo-format file itself)
    model.zip                    the latest model (end of training or Ctrl-C)
    vecnormalize.pkl             its VecNormalize statistics (when normalize is on)
    best_model.zip               best on the held-out suite (when eval_freq > 0)
    best_model_vecnormalize.pkl  its statistics; best.json: its metrics
    checkpoints/step_<N>.zip     periodic checkpoints (+ step_<N>_vecnormalize.pkl)
    episodes.csv                 every training episode: the learning curve
    evaluations.csv              every held-out evaluation
    progress.csv, tb/            SB3's logger (CSV and TensorBoard)

Every file is written atomically. Ctrl-C saves a checkpoint and ``model.zip`` before
returning; :func:`resume` continues from the newest checkpoint (model, optimiser,
VecNormalize statistics and the step count) until ``n_timesteps``.

Nothing is lost when the process is killed outright (SIGKILL, power loss): the newest
periodic checkpoint is complete, the CSV rows written after it (and a half-written last row)
are dropped on resume, and ``best_model.zip`` with ``best.json`` stay as they are (the best
model found is kept even when it was found after that checkpoint; the resumed run has to beat
its score to replace it). A truncated or corrupt checkpoint is named in a warning and the
previous one is used (:mod:`agents.checkpoints`).

:func:`train` checks the whole config before it creates the run folder: the eval suite, the
env keywords (it builds and resets one env, and one env of each suite cell), the vector
env and the PPO model; a mistake leaves nothing behind. A folder that a failed or killed start
left without a checkpoint does not block a fresh run of the same name: its files are replaced.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import HumanOutputFormat, KVWriter, Logger
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from agents.callbacks import (
    EpisodeLogCallback,
    HeldOutEvalCallback,
    PeriodicCheckpointCallback,
    ResumableCSVOutputFormat,
    truncate_after,
)
from agents.checkpoints import (
    checkpoints,
    read_checkpoint,
    remove_stale_temporaries,
    save_checkpoint,
)
from agents.errors import UsageError
from agents.fileio import atomic_save_model, atomic_save_pickle, atomic_write_text
from agents.interrupt import InterruptWatch, RaiseOnInterrupt
from agents.ppo_config import PPOConfig, build_ppo_kwargs, load_ppo_config, ppo_config_to_yaml
from agents.suite import BenchmarkSuite, load_suite
from agents.vec import make_vec_env

__all__ = ["TrainResult", "check_config", "eval_suite_for", "holds_run", "resume", "train"]


@dataclass(frozen=True)
class TrainResult:
    """How a training session ended."""

    run_dir: Path
    model_path: Path
    num_timesteps: int  # the model's total env steps [steps]
    session_steps: int  # env steps done in this session [steps]
    wall_time: float  # in model.learn this session (final evaluation excluded) [s]
    interrupted: bool  # stopped by Ctrl-C (a checkpoint was saved)
    eval_time: float = 0.0  # of wall_time, in the held-out evaluations [s]

    @property
    def steps_per_second(self) -> float:
        return self.session_steps / self.wall_time if self.wall_time > 0 else 0.0


def _registered_vehicle(env_id: str) -> str:
    """The vehicle an env id is registered with (``vehicle`` kwarg; differential if none)."""
    import importlib

    import gymnasium as gym

    namespace = env_id.split(":")[-1].split("/")[0] if "/" in env_id else None
    if namespace:
        try:
            importlib.import_module(namespace)
        except ImportError:
            pass
    try:
        spec = gym.spec(env_id.split(":")[-1])
    except gym.error.Error:
        return "differential"
    return str(spec.kwargs.get("vehicle", "differential"))


def eval_suite_for(config: PPOConfig) -> BenchmarkSuite | None:
    """The held-out suite of ``config``: its tracks, on the training env's settings.

    The suite's tracks (and scenarios) are kept; the env id, vehicle, localiser (when the
    training sets one) and every other env keyword come from the training config, so the
    observation space is the one the policy is trained on. A training track that is one of
    the suite's tracks is refused: they must be held out.
    """
    if not config.eval_suite:
        return None
    suite = load_suite(config.eval_suite)
    kwargs = dict(config.env_kwargs)
    track = kwargs.pop("track", "random")
    if isinstance(track, str) and track in suite.named_tracks():
        raise UsageError(
            f"training track {track!r} is one of the eval suite's held-out tracks "
            f"({config.eval_suite}); train on other tracks (e.g. random)"
        )
    vehicle = kwargs.pop("vehicle", None) or _registered_vehicle(config.env_id)
    localiser = kwargs.pop("localiser", None)
    if localiser is not None and not isinstance(localiser, str):
        raise UsageError(
            "with an eval_suite, env_kwargs.localiser must be a localiser name; "
            "set its parameters in an env config file (env_kwargs.config)"
        )
    kwargs.pop("scenario", None)
    return suite.replace(
        env_id=config.env_id,
        vehicles=(vehicle,),
        localisers=(localiser,) if localiser is not None else None,
        env_kwargs=kwargs,
        episodes=config.eval_episodes,
        max_episode_steps=config.max_episode_steps,
    )


def _logger(run_dir: Path, verbose: int) -> Logger:
    formats: list[KVWriter] = [ResumableCSVOutputFormat(str(run_dir / "progress.csv"))]
    try:
        from stable_baselines3.common.logger import TensorBoardOutputFormat

        formats.append(TensorBoardOutputFormat(str(run_dir / "tb")))
    except ImportError:  # tensorboard not installed: CSV only
        pass
    if verbose > 0:
        formats.append(HumanOutputFormat(sys.stdout))
    return Logger(folder=str(run_dir), output_formats=formats)


def _build_env(config: PPOConfig, seed: int) -> VecEnv:
    """The training envs with the zoo's wrappers: ``env_wrapper`` (outside the Monitor), the
    safety stop (``mobrob.safety_stop``, :mod:`agents.safety_filter`), ``vec_env_wrapper``,
    then ``frame_stack`` (VecNormalize goes on top of them)."""
    venv = make_vec_env(
        config.env_id,
        config.n_envs,
        config.env_kwargs,
        seed,
        vec_env=config.vec_env,
        max_episode_steps=config.max_episode_steps,
        wrapper=config.env_wrappers(),
        monitor_kwargs=config.monitor_kwargs,
    )
    safety = config.safety_params()
    if safety is not None:  # on the raw envs: the followers' safety stop on PPO's action
        from agents.safety_filter import forward_only, wrap_training_envs

        forward = forward_only(config.safety_stop)
        venv = wrap_training_envs(venv, safety, config.env_id, config.env_kwargs, forward)
    for cls, kwargs in config.vec_env_wrappers():
        venv = cls(venv, **kwargs)
    if config.frame_stack is not None:
        from stable_baselines3.common.vec_env import VecFrameStack

        venv = VecFrameStack(venv, config.frame_stack)
    return venv


def _carry_safety_stop(model: PPO, config: PPOConfig) -> None:
    """Put ``mobrob.safety_stop`` on the model, so every .zip it saves carries it and every
    evaluation of it (the validation here, ``mobrob eval``, ...) applies the same filter
    (:mod:`agents.safety_filter`)."""
    from agents.safety_filter import MODEL_ATTR

    setattr(model, MODEL_ATTR, config.safety_stop if config.safety_params() else None)


def _carry_frame_stack(model: PPO, config: PPOConfig) -> None:
    """Put ``frame_stack`` on the model (None: none), so every .zip it saves carries it and
    every evaluation of it stacks the bare env's observations as VecFrameStack did here
    (:class:`agents.policies.FrameStackPolicy`)."""
    from agents.policies import FRAME_STACK_ATTR

    setattr(model, FRAME_STACK_ATTR, config.frame_stack)


def _learn(
    model: PPO,
    config: PPOConfig,
    run_dir: Path,
    resume_from: int | None,
    progress_bar: bool,
    verbose: int,
    callbacks: Sequence[BaseCallback],
) -> TrainResult:
    """Run ``model.learn`` up to ``config.n_timesteps``; save everything however it ends."""
    suite = eval_suite_for(config)
    logger = _logger(run_dir, verbose)
    model.set_logger(logger)
    episode_log = EpisodeLogCallback(run_dir / "episodes.csv", resume_from=resume_from)
    watch = InterruptWatch()
    cbs: list[BaseCallback] = [RaiseOnInterrupt(watch), episode_log]
    if config.checkpoint_freq > 0:
        cbs.append(
            PeriodicCheckpointCallback(
                run_dir / "checkpoints", config.checkpoint_freq, config.keep_checkpoints
            )
        )
    evaluator = None
    if suite is not None and config.eval_freq > 0:
        evaluator = HeldOutEvalCallback(suite, run_dir, config.eval_freq, config.select_by)
        cbs.append(evaluator)
    from agents.episode_terms import EpisodeTermsCallback

    cbs.append(EpisodeTermsCallback())  # reward terms, localisation error -> TensorBoard
    cbs.extend(config.build_callbacks())  # the config's `callback` entries
    cbs.extend(callbacks)
    start_steps = int(model.num_timesteps)
    remaining = config.n_timesteps - start_steps
    interrupted = False
    start = time.perf_counter()
    learn_end: float | None = None
    final_eval = 0.0
    try:
        with watch:
            model.learn(
                remaining,
                callback=CallbackList(cbs),
                progress_bar=progress_bar,
                reset_num_timesteps=resume_from is None,
            )
            learn_end = time.perf_counter()
            if evaluator is not None and evaluator.last_eval_step != model.num_timesteps:
                before = evaluator.seconds
                evaluator.evaluate_now()  # the final model competes for best_model too
                final_eval = evaluator.seconds - before  # not in wall_time
            if watch.requested:  # a SIGINT that landed where it was swallowed
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        interrupted = True
    finally:
        wall = (learn_end or time.perf_counter()) - start
        episode_log.close()
        vecnorm = model.get_vec_normalize_env()
        save_checkpoint(model, run_dir / "checkpoints", config.keep_checkpoints)
        if vecnorm is not None:
            atomic_save_pickle(vecnorm, run_dir / "vecnormalize.pkl")
        atomic_save_model(model, run_dir / "model.zip")
        logger.close()
        try:
            model.get_env().close()
        except (EOFError, BrokenPipeError, ConnectionError):  # workers died on Ctrl-C
            pass
    return TrainResult(
        run_dir=run_dir,
        model_path=run_dir / "model.zip",
        num_timesteps=int(model.num_timesteps),
        session_steps=int(model.num_timesteps) - start_steps,
        wall_time=wall,
        interrupted=interrupted,
        eval_time=evaluator.seconds - final_eval if evaluator is not None else 0.0,
    )


def train(
    config: PPOConfig,
    run_dir: str | Path,
    *,
    progress_bar: bool = False,
    verbose: int = 0,
    n_threads: int = 1,
    device: str = "cpu",
    overwrite: bool = False,
    callbacks: Sequence[BaseCallback] = (),
) -> TrainResult:
    """Train a new PPO run into ``run_dir`` (see the module docstring for what it holds).

    Args:
        config: the resolved training config.
        run_dir: the run folder; it must not hold a run already unless ``overwrite``.
        progress_bar: show SB3's tqdm/rich progress bar.
        verbose: 1 prints SB3's log tables.
        n_threads: ``torch.set_num_threads`` (1 is fastest for small MLPs on 2 cores).
        device: torch device ("cpu"; small MLP policies gain nothing from a GPU).
        overwrite: replace an existing run in ``run_dir``.
        callbacks: extra SB3 callbacks.
    """
    run_dir = Path(run_dir)
    if holds_run(run_dir) and not overwrite:
        raise UsageError(
            f"{run_dir} already holds a run; continue it with "
            f"`mobrob train --resume {run_dir}` or pick another --name"
        )
    # Everything that can fail on the config fails here, before the run folder exists.
    check_config(config)
    torch.set_num_threads(n_threads)
    set_random_seed(config.seed)
    venv: VecEnv = _build_env(config, config.seed)
    try:
        norm = config.normalize_kwargs()
        if norm is not None:
            venv = VecNormalize(venv, **norm)
        model = PPO(
            config.policy,
            venv,
            seed=config.seed,
            device=device,
            verbose=verbose,
            **build_ppo_kwargs(config),
        )
    except BaseException:
        venv.close()
        raise
    _carry_safety_stop(model, config)
    _carry_frame_stack(model, config)
    if run_dir.exists() and overwrite:
        import shutil

        shutil.rmtree(run_dir)
    else:
        _clear_failed_run(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yaml", ppo_config_to_yaml(config))
    return _learn(model, config, run_dir, None, progress_bar, verbose, callbacks)


#: What a run folder holds (the module docstring); a failed run's leftovers are these.
RUN_FILES = ("config.yaml", "model.zip", "vecnormalize.pkl", "best_model.zip",
              "best_model_vecnormalize.pkl", "best.json", "episodes.csv", "evaluations.csv",
              "progress.csv")  # fmt: skip
_RUN_FOLDERS = ("checkpoints", "tb")


def holds_run(run_dir: Path) -> bool:
    """``run_dir`` holds a run that can be resumed: its config and a checkpoint (or its
    final model). A folder that a failed start left without either holds none."""
    has_model = (run_dir / "model.zip").is_file() or bool(checkpoints(run_dir / "checkpoints"))
    return (run_dir / "config.yaml").is_file() and has_model


def _clear_failed_run(run_dir: Path) -> None:
    """Remove what a run that never reached a checkpoint left in ``run_dir`` (a killed or
    failed start), so that a fresh run of the same name starts clean; other files stay."""
    import shutil

    if not (run_dir / "config.yaml").is_file() or holds_run(run_dir):
        return  # not a run folder (nothing of ours to remove), or a run that can be resumed
    for name in RUN_FILES:
        (run_dir / name).unlink(missing_ok=True)
    for name in _RUN_FOLDERS:
        shutil.rmtree(run_dir / name, ignore_errors=True)
    remove_stale_temporaries(run_dir)


def check_config(config: PPOConfig) -> None:
    """Fail now, with the env's own message, on anything in ``config`` that would fail
    later: the eval suite, and the env kwargs (one training env and one env of every suite
    cell are built and reset)."""
    from agents.evaluate import make_cell_env
    from agents.vec import make_env

    suite = eval_suite_for(config)
    env = make_env(config.env_id, config.env_kwargs, config.max_episode_steps)
    try:
        env.reset(seed=config.seed)
    finally:
        env.close()
    for cell in suite.cells() if suite is not None else ():
        env = make_cell_env(suite, cell)
        try:
            env.reset(seed=suite.base_seed)
        finally:
            env.close()


def resume(
    run_dir: str | Path,
    *,
    n_timesteps: int | None = None,
    progress_bar: bool = False,
    verbose: int = 0,
    n_threads: int = 1,
    device: str = "cpu",
    callbacks: Sequence[BaseCallback] = (),
) -> TrainResult:
    """Continue the run in ``run_dir`` from its newest checkpoint up to ``n_timesteps``.

    ``n_timesteps`` (default: the config's) is the new total; raising it extends a finished
    run. The envs are reseeded with ``seed + steps done`` so the run does not replay the
    episodes it has already seen.
    """
    run_dir = Path(run_dir)
    cfg_path = run_dir / "config.yaml"
    if not cfg_path.is_file():
        raise FileNotFoundError(f"no run to resume in {run_dir} (config.yaml not found)")
    config = load_ppo_config(cfg_path)
    if n_timesteps is not None:
        config = config.replace(n_timesteps=n_timesteps)
        atomic_write_text(cfg_path, ppo_config_to_yaml(config))
    folder = run_dir / "checkpoints"
    for where in (run_dir, folder):
        remove_stale_temporaries(where)
    ckpt = read_checkpoint(folder, normalize=config.normalize is not False)
    if ckpt is None:
        raise UsageError(
            f"{run_dir} has no checkpoint to resume from (checkpoints/ is empty): start it "
            "afresh with `mobrob train` and the same --name (a run folder without a checkpoint "
            "does not block a fresh run)"
        )
    steps = ckpt.steps
    if steps >= config.n_timesteps:
        raise UsageError(
            f"{run_dir} is already trained for {steps} steps (n_timesteps "
            f"{config.n_timesteps}); pass --n-timesteps N > {steps} to extend it"
        )
    for name in ("progress.csv",):
        truncate_after(run_dir / name, steps, column="time/total_timesteps")
    truncate_after(run_dir / "evaluations.csv", steps)
    torch.set_num_threads(n_threads)
    set_random_seed(config.seed + steps)
    venv: VecEnv = _build_env(config, config.seed + steps)
    try:
        if ckpt.vecnormalize is not None:
            ckpt.vecnormalize.set_venv(venv)  # what VecNormalize.load does
            venv = ckpt.vecnormalize
            venv.training = True
        model: Any = PPO.load(ckpt.path, env=venv, device=device)
    except BaseException:
        venv.close()
        raise
    model.verbose = verbose
    _carry_safety_stop(model, config)
    _carry_frame_stack(model, config)
    return _learn(model, config, run_dir, steps, progress_bar, verbose, callbacks)

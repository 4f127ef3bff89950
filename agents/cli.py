"""The ``mobrob`` command line: train, eval, compare, sweep, bench, video, play.

Every subcommand has ``--help`` (with defaults). A mistake the user can fix (a missing file,
an unknown agent, a model trained for another observation space, a bad config value) prints
one line ``mobrob <cmd>: error: ...`` and exits with code 2 (``--debug`` shows the traceback).
The parser (every subcommand's arguments and help) is in :mod:`agents.cli_parser`.
"""

from __future__ import annotations

import argparse
import difflib
import runpy
import sys
from collections.abc import Sequence
from pathlib import Path

from agents.cli_args import agent_spec, check_output, resolve_input
from agents.cli_parser import (
    DEFAULT_ENV_ID,
    DEFAULT_PPO_CONFIG,
    build_parser,
    default_ppo_config,
    pick_env_id,
)
from agents.errors import UsageError
from agents.suite import repo_root

__all__ = ["DEFAULT_PPO_CONFIG", "build_parser", "main"]


def _runner_session(args: argparse.Namespace):
    """(context manager, runner): a Ray session and ``ray_runner`` when asked, else serial."""
    import contextlib

    if not (args.ray or args.ray_address):
        return contextlib.nullcontext(0.0), None
    from agents.ray_eval import ray_runner
    from agents.ray_runtime import ray_session

    return ray_session(args.ray_address, num_cpus=args.ray_cpus), ray_runner


# ---------------------------------------------------------------- commands


def _cmd_train(args: argparse.Namespace) -> int:
    from agents.ppo_config import load_ppo_config
    from agents.train import resume, train

    common = {
        "progress_bar": not args.no_progress_bar,
        "verbose": args.verbose,
        "n_threads": args.threads,
        "device": args.device,
    }
    if args.seeds and args.resume:
        raise UsageError("--seeds starts new runs; resume each run with --resume RUN_DIR")
    if (args.ray or args.ray_address) and not args.seeds:
        raise UsageError("--ray trains the runs of --seeds in parallel; add --seeds 0 1 2 ...")
    if args.resume:
        result = resume(args.resume, n_timesteps=args.n_timesteps, **common)
    else:
        from agents.ppo_config import env_ids_in

        args.config = resolve_input(args.config or default_ppo_config(args.env_id))
        env_id = args.env_id
        if env_id is None:
            env_id = pick_env_id(env_ids_in(args.config) if Path(args.config).is_file() else [])
        config = load_ppo_config(args.config, env_id)
        changes = {
            "n_timesteps": args.n_timesteps,
            "seed": args.seed,
            "n_envs": args.n_envs,
            "vec_env": args.vec_env,
        }
        changes = {k: v for k, v in changes.items() if v is not None}
        config = config.replace(**changes)
        if args.seeds:
            return _train_seeds(args, config)
        name = args.name or (
            f"{Path(args.config).stem}_{config.env_id.split('/')[-1]}_s{config.seed}"
        )
        result = train(config, Path(args.runs_dir) / name, overwrite=args.overwrite, **common)
    status = "interrupted" if result.interrupted else "done"
    print(
        f"{status}: {result.num_timesteps} steps in {result.run_dir} "
        f"({result.session_steps} this session, {result.steps_per_second:.0f} steps/s)"
    )
    if result.interrupted:
        print(f"checkpoint saved; continue with: mobrob train --resume {result.run_dir}")
        return 130
    return 0


def _train_seeds(args: argparse.Namespace, config) -> int:
    from agents.ray_train import format_seed_table, train_seeds

    name = args.name or f"{Path(args.config).stem}_{config.env_id.split('/')[-1]}"
    session, runner = _runner_session(args)
    with session:
        summary = train_seeds(
            config,
            args.seeds,
            args.runs_dir,
            name,
            use_ray=runner is not None,
            overwrite=args.overwrite,
            n_threads=args.threads,
        )
    print(format_seed_table(summary))
    print(f"wrote {Path(args.runs_dir) / (name + '_seeds.json')}")
    return 0


def _suite_from_args(args: argparse.Namespace):
    from agents.suite import load_suite, with_env_id

    suite = load_suite(args.suite)
    suite = suite.replace(
        episodes=args.episodes,
        base_seed=args.seed,
        tracks=args.track,
        localisers=args.localiser,
        max_episode_steps=args.max_episode_steps,
    )
    return with_env_id(suite, args.env_id, args.vehicle)


def _cmd_eval(args: argparse.Namespace) -> int:
    from agents.evaluate import evaluate, format_table
    from agents.policies import load_agent

    for option in ("json", "csv", "trajectories"):
        check_output(f"--{option}", getattr(args, option))
    suite = _suite_from_args(args)
    agent = load_agent(agent_spec(args.agent))
    session, runner = _runner_session(args)
    with session:
        result = evaluate(
            agent, suite, record="all" if args.trajectories else "none", runner=runner
        )
    print(
        f"{agent.name} on suite {suite.name} ({len(result.episodes)} episodes, "
        f"{result.wall_time:.1f} s)"
    )
    print(format_table([*result.cells.items(), ("overall", result.overall)]))
    if args.json:
        print(f"wrote {result.write_json(args.json)}")
    if args.csv:
        print(f"wrote {result.write_csv(args.csv)}")
    if args.trajectories:
        print(f"wrote {result.save_trajectories(args.trajectories)}")
    return 0


def applicable_baselines(vehicles) -> list[str]:
    """The baselines that can drive at least one of ``vehicles`` (stop_turn_go: differential)."""
    from agents.policies import baseline_names
    from baselines import applies_to
    from mobrob_gym.world import make_vehicle

    specs = [make_vehicle(v).spec for v in vehicles]
    return [n for n in baseline_names() if any(applies_to(n, spec) for spec in specs)]


def shipped_models(vehicles, env_id: str = DEFAULT_ENV_ID) -> list[str]:
    """The trained models shipped for ``env_id``'s version that exist: on a v0 id
    ``models/ppo_<vehicle>/model.zip``, on any other the run folder ``models/ppo_<vehicle>-v1``
    (its ``best_model.zip``, the best validation checkpoint)."""
    if env_id.endswith("-v0"):
        found = [repo_root() / "models" / f"ppo_{v}" / "model.zip" for v in vehicles]
        return [str(p) for p in found if p.is_file()]
    found = [repo_root() / "models" / f"ppo_{v}-v1" for v in vehicles]
    return [str(p) for p in found if (p / "model.zip").is_file()]


def _cmd_compare(args: argparse.Namespace) -> int:
    from agents.compare import compare
    from agents.evaluate import format_table

    suite = _suite_from_args(args)
    given = [agent_spec(a) for a in args.agents] if args.agents else None
    agents = given or (
        applicable_baselines(suite.vehicles) + shipped_models(suite.vehicles, suite.env_id)
    )
    if not agents:
        raise UsageError("no agents: pass --agents (the baselines package is not installed)")
    out = Path(args.reports_dir) / (args.name or suite.name)

    def progress(result):
        print(
            f"  {result.agent}: success {result.overall['success_rate']:.2f} "
            f"({result.wall_time:.1f} s)",
            flush=True,
        )

    session, runner = _runner_session(args)
    with session:
        comp = compare(
            agents,
            suite,
            out,
            video=not args.no_video,
            learning_curves=[Path(r) for r in args.run],
            on_result=progress,
            runner=runner,
        )
    print(format_table([(r.agent, r.overall) for r in comp.results], first="agent"))
    print(f"wrote {out / 'LEADERBOARD.md'} ({len(comp.figures)} figures, {len(comp.videos)} GIFs)")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from agents.ray_runtime import ray_session
    from agents.ray_sweep import run_sweep
    from agents.sweep import load_sweep

    sweep = load_sweep(args.config)
    with ray_session(args.ray_address, num_cpus=args.ray_cpus) as startup:
        print(f"sweep {sweep.name}: Ray ready in {startup:.1f} s", flush=True)
        result = run_sweep(
            sweep,
            args.out,
            resume=args.resume,
            retry_errored=args.retry_errored,
            overwrite=args.overwrite,
        )
    ok = [r for r in result.rows if r["status"] == "ok"]
    print(f"{len(ok)} of {len(result.rows)} trials finished; wrote {result.out_dir / 'trials.csv'}")
    for row in result.failed:
        print(f"  trial {row['trial_id']} failed: {row['error']}")
    for path in result.best.values():
        print(f"best configuration: {path}")
    if result.incomplete:
        print(
            f"not every trial ran ({', '.join(result.incomplete)}); continue with: mobrob sweep "
            f"--config {args.config} --out {result.out_dir} --resume"
        )
        return 130
    return 0


def _bench_names() -> list[str]:
    folder = repo_root() / "benchmarks"
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.glob("*.py") if not p.stem.startswith("_"))


def _cmd_bench(args: argparse.Namespace) -> int:
    names = _bench_names()
    if args.list or (args.name is None and "run_all" not in names):
        print("benchmarks:" if names else "no benchmark scripts in benchmarks/ yet")
        for n in names:
            print(f"  {n}")
        return 0
    name = args.name or "run_all"
    if name not in names and f"bench_{name}" in names:
        name = f"bench_{name}"
    if name not in names:
        close = difflib.get_close_matches(name, names, n=1, cutoff=0.0)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UsageError(f"unknown benchmark {name!r}{hint} (see mobrob bench --list)")
    root = str(repo_root())
    if root not in sys.path:
        sys.path.insert(0, root)
    old_argv = sys.argv
    sys.argv = [f"benchmarks/{name}.py", *args.args]
    try:
        runpy.run_module(f"benchmarks.{name}", run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = old_argv
    return 0


def _cmd_video(args: argparse.Namespace) -> int:
    from agents.policies import load_agent
    from agents.suite import registered_vehicle
    from agents.video import check_video_path, record_gif

    check_output("--out", args.out)
    check_video_path(args.out)
    fixed = registered_vehicle(args.env_id)
    if args.vehicle and fixed is not None and args.vehicle != fixed:
        raise UsageError(
            f"{args.env_id} is the {fixed} robot, but --vehicle {args.vehicle} was asked for: "
            "drop --vehicle, or use an env id of that vehicle"
        )
    agent = load_agent(agent_spec(args.agent))
    kwargs = {"track": args.track, "localiser": args.localiser}
    if args.vehicle and fixed is None:
        kwargs["vehicle"] = args.vehicle
    view = {"follow": args.follow, "zoom": args.zoom}
    if args.particle_size is not None:
        view["particle_size"] = args.particle_size
    kwargs["render"] = view
    res = record_gif(
        agent,
        args.out,
        env_id=args.env_id,
        env_kwargs=kwargs,
        seed=args.seed,
        every=args.every,
        fps=args.fps,
        max_steps=args.max_steps,
        render_size=args.size,
    )
    print(
        f"wrote {res.path}: {res.frames} frames, {res.steps} steps, "
        f"{'success' if res.success else 'no success'}, return {res.episode_return:.2f}"
    )
    return 0


def _cmd_play(args: argparse.Namespace) -> int:
    from agents.play import run_play

    return run_play(args)


_COMMANDS = {"train": _cmd_train, "eval": _cmd_eval, "compare": _cmd_compare,
             "sweep": _cmd_sweep, "bench": _cmd_bench, "video": _cmd_video,
             "play": _cmd_play}  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 2 usage error, 130 interrupted)."""
    args = build_parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except KeyboardInterrupt:
        print(f"mobrob {args.command}: interrupted", file=sys.stderr)
        return 130
    except (UsageError, FileNotFoundError, ValueError, TypeError) as exc:
        if args.debug:
            raise
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"mobrob {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except Exception as exc:
        if args.debug or not _is_gym_error(exc):
            raise
        print(f"mobrob {args.command}: error: {exc}", file=sys.stderr)
        return 2


def _is_gym_error(exc: Exception) -> bool:
    import gymnasium.error

    return isinstance(exc, gymnasium.error.Error)


if __name__ == "__main__":
    sys.exit(main())

"""``mobrob play``: drive the robot with the keyboard (the session itself:
:mod:`mobrob_gym.rendering.teleop`; the keys: :mod:`mobrob_gym.rendering.teleop_keys`).

By default the episode's rules are relaxed so that the robot can be driven freely: leaving the
corridor, standing still and the time limit end an episode only after an hour
(``episode.corridor_margin`` 1000 m, ``stall_time`` and ``time_limit`` 3600 s); a collision
still ends it (and the episode restarts). ``--strict`` keeps the env's rules.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from agents.errors import UsageError

__all__ = ["FREE_DRIVE", "play_env_kwargs", "run_play"]

FREE_DRIVE = {"corridor_margin": 1000.0, "stall_time": 3600.0, "time_limit": 3600.0}  # [m, s, s]


def play_env_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """The env's keyword arguments from ``mobrob play``'s options."""
    kwargs: dict[str, Any] = {"localiser": args.localiser, "render_size": args.size}
    if args.track:
        kwargs["track"] = args.track
    if args.vehicle:
        kwargs["vehicle"] = args.vehicle
    if args.localiser_mode:
        kwargs["start"] = {"localiser_mode": args.localiser_mode}
    if not args.strict:
        kwargs["episode"] = dict(FREE_DRIVE)
    render: dict[str, Any] = {"follow": bool(args.follow), "zoom": float(args.zoom)}
    if args.particle_size is not None:
        render["particle_size"] = args.particle_size
    kwargs["render"] = render
    return kwargs


def _script(args: argparse.Namespace):
    from mobrob_gym.rendering.teleop_keys import parse_keys, parse_script

    if args.script and args.keys:
        raise UsageError("give --script FILE or --keys KEYS, not both")
    if args.script:
        path = Path(args.script)
        if not path.is_file():
            raise UsageError(f"--script {args.script}: no such file")
        return parse_script(path.read_text())
    if args.keys:
        return parse_keys(args.keys)
    return None


def run_play(args: argparse.Namespace) -> int:
    """Run ``mobrob play`` with parsed ``args``; prints a summary line, returns 0."""
    import gymnasium as gym

    from agents.cli_args import check_output
    from agents.suite import registered_vehicle
    from mobrob_gym.rendering.demo import save_png
    from mobrob_gym.rendering.teleop import Teleop

    check_output("--save-frame", args.save_frame)
    if args.save_frame and not args.save_frame.lower().endswith(".png"):
        raise UsageError(f"--save-frame {args.save_frame}: write a .png")
    script = _script(args)
    if args.headless and script is None:
        raise UsageError("--headless reads no keyboard: give --script FILE or --keys KEYS")
    fixed = registered_vehicle(args.env_id)
    if args.vehicle and fixed is not None and args.vehicle != fixed:
        raise UsageError(
            f"{args.env_id} is the {fixed} robot, but --vehicle {args.vehicle} was asked for: "
            "drop --vehicle, or use an env id of that vehicle"
        )
    kwargs = play_env_kwargs(args)
    if fixed is not None:
        kwargs.pop("vehicle", None)
    env = gym.make(args.env_id, disable_env_checker=True, **kwargs)
    try:
        session = Teleop(
            env,
            seed=args.seed,
            mode="rgb_array" if args.headless else "human",
            script=script,
            speed=args.speed,
            fps=args.fps,
            ghost=not args.no_dead_reckoning,
        )
        result = session.run(max_steps=args.max_steps)
    finally:
        env.close()
    print(
        f"played {result.steps} steps, {result.episodes} episodes, {result.kidnaps} kidnaps "
        f"(ended by {result.ended_by})"
    )
    if args.save_frame and result.frame is not None:
        save_png(result.frame, args.save_frame)
        print(f"wrote {args.save_frame}")
    return 0

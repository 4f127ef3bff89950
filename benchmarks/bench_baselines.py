"""Benchmark the classical path followers: controller x vehicle x localiser over named tracks.

For every controller that applies to a vehicle, every localiser, every track and seeds
``0..N-1``, one episode (``env.reset(seed=seed)``, the env's own time limit). Reported per
controller x vehicle x localiser:

- ``success_rate``: fraction of episodes ending with ``info["is_success"]``;
- ``cross_track_rms`` [m]: RMS of the true cross-track error over all steps of all episodes;
- ``mean_time`` [s]: mean simulated time to complete, over the successful episodes (None if
  none succeeded);
- ``collision_rate``: fraction of episodes with at least one wall contact;
- ``episodes``, ``steps`` and ``steps_per_s`` (wall clock, env and controller together).

Printed as a Markdown table; ``--json FILE`` also writes the rows (and the arguments)::

    .venv/bin/python -m benchmarks.bench_baselines --seeds 10
    .venv/bin/python -m benchmarks.bench_baselines --seeds 2 --localisers oracle mcl \\
        --tracks line circle --json bench.json
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import mobrob_gym
from baselines import CONTROLLER_NAMES, applies_to, make_controller

VEHICLES = ("differential", "tricycle_front", "tricycle_rear", "ackermann")
LOCALISERS = ("oracle", "odometry", "ekf", "mcl")
TRACKS = ("line", "circle", "square", "zigzag", "s_curve", "figure_eight", "slalom", "hairpin")


def run_episode(env: gym.Env, ctrl: Any, seed: int) -> dict[str, Any]:
    """One episode of ``ctrl`` on ``env``: success, squared errors, time, collision, steps."""
    obs, info = env.reset(seed=seed)
    ctrl.reset()
    sq, steps, collided, success, t = 0.0, 0, False, False, 0.0
    while True:
        action, _ = ctrl.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        sq += float(info["cross_track_error"]) ** 2
        collided |= bool(info["collision"])
        t = float(info.get("t", steps))
        if terminated or truncated:
            success = bool(info["is_success"])
            break
    return {"success": success, "sq": sq, "steps": steps, "collision": collided, "time": t}


def bench(
    controllers: Sequence[str],
    vehicles: Sequence[str],
    localisers: Sequence[str],
    tracks: Sequence[str],
    seeds: int,
) -> list[dict[str, Any]]:
    """The benchmark rows (see the module docstring)."""
    acc: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    wall: dict[tuple[str, str, str], float] = {}
    for vehicle in vehicles:
        for localiser in localisers:
            for track in tracks:
                env = gym.make(
                    "mobrob_gym/PathFollow-v0", vehicle=vehicle, localiser=localiser, track=track
                )
                spec = mobrob_gym.describe(env).vehicle
                for name in controllers:
                    if not applies_to(name, spec):
                        continue
                    ctrl = make_controller(name, env)
                    key = (name, vehicle, localiser)
                    t0 = time.perf_counter()
                    for seed in range(seeds):
                        acc.setdefault(key, []).append(run_episode(env, ctrl, seed))
                    wall[key] = wall.get(key, 0.0) + time.perf_counter() - t0
                env.close()
    rows = []
    for (name, vehicle, localiser), eps in acc.items():
        steps = sum(e["steps"] for e in eps)
        done = [e["time"] for e in eps if e["success"]]
        rows.append({
            "controller": name,
            "vehicle": vehicle,
            "localiser": localiser,
            "episodes": len(eps),
            "success_rate": float(np.mean([e["success"] for e in eps])),
            "cross_track_rms": math.sqrt(sum(e["sq"] for e in eps) / max(steps, 1)),
            "mean_time": float(np.mean(done)) if done else None,
            "collision_rate": float(np.mean([e["collision"] for e in eps])),
            "steps": steps,
            "steps_per_s": steps / max(wall[(name, vehicle, localiser)], 1e-9),
        })  # fmt: skip
    return rows


def markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as a Markdown table."""
    out = [
        "| controller | vehicle | localiser | episodes | success | cte RMS [m] | "
        "time [s] | collisions | steps/s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        t = f"{r['mean_time']:.1f}" if r["mean_time"] is not None else "-"
        out.append(
            f"| {r['controller']} | {r['vehicle']} | {r['localiser']} | {r['episodes']} | "
            f"{r['success_rate']:.2f} | {r['cross_track_rms']:.3f} | {t} | "
            f"{r['collision_rate']:.2f} | {r['steps_per_s']:.0f} |"
        )
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.bench_baselines",
        description="Success rate, cross-track RMS, time to complete and collision rate of "
        "the classical path followers per controller x vehicle x localiser, over named "
        "tracks x seeds (one episode each).",
    )
    parser.add_argument("--seeds", type=int, default=3, help="seeds per track (default 3)")
    for what, choices, metavar in (
        ("controllers", CONTROLLER_NAMES, "NAME"),
        ("vehicles", VEHICLES, "KIND"),
        ("localisers", LOCALISERS, "NAME"),
    ):
        parser.add_argument(
            f"--{what}",
            nargs="+",
            default=list(choices),
            choices=choices,
            metavar=metavar,
            help=f"{what} (default all: {' '.join(choices)})",
        )
    parser.add_argument(
        "--tracks",
        nargs="+",
        default=list(TRACKS),
        metavar="TRACK",
        help=f"named tracks (default: {' '.join(TRACKS)})",
    )
    parser.add_argument(
        "--json",
        type=Path,
        default=None,
        metavar="FILE",
        help="also write the rows and arguments to this JSON file",
    )
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    t0 = time.perf_counter()
    rows = bench(args.controllers, args.vehicles, args.localisers, args.tracks, args.seeds)
    elapsed = time.perf_counter() - t0
    print(markdown(rows))
    print(
        f"\n{sum(r['episodes'] for r in rows)} episodes, tracks {' '.join(args.tracks)}, "
        f"{args.seeds} seeds, {elapsed:.1f} s wall"
    )
    if args.json is not None:
        args.json.write_text(json.dumps({
            "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
            "rows": rows,
            "wall_s": elapsed,
        }, indent=2))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

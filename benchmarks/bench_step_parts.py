"""The cost of each part of one env step, as a table (microseconds per step).

Run::

    .venv/bin/python -m benchmarks.bench_step_parts                    # default env
    .venv/bin/python -m benchmarks.bench_step_parts --env-id mobrob_gym/PathFollow-v1
    .venv/bin/python -m benchmarks.bench_step_parts --vehicle ackermann --localiser ekf
    .venv/bin/python -m benchmarks.bench_step_parts --steps 2000 --repeats 5

How: the env runs its own ``step`` unchanged; the parts it calls are wrapped (after every
reset, on the episode's objects) with a timer, so the table always matches what ``step``
really does. Parts:

- ``physics``: ``world.step_control(k)`` (wheel-speed loops + k substeps of contact + pymunk;
  the people's walk, ``world.people.step``, listed separately where the world has people);
- ``odometry``: ``vehicle.read_increments()``;
- ``sensors``: ``sensors.read`` (its ``scanner.read`` share listed separately);
- ``localiser``: ``loc.step(increments, readings)``, the localiser's whole step; its
  ``predict`` / ``update`` / ``estimate`` listed separately where it calls them (MCL's fused
  step calls none of them, except ``estimate`` on a multimodal or tempered belief), and MCL's
  compiled step without a measurement term (``no-scan``: the steps between two scans of a
  scanner with a ``scan_rate``, v1);
- ``tracking``: the two path trackers (true and estimated pose projected onto the path);
- ``termination``: the episode-end rules and the stall clock (``Termination.check``);
- ``observation`` (``env.observer.observe``) and ``reward``;
- ``glue``: what is left of ``step`` (the action check, the info dict, bookkeeping, the
  timers' own overhead, about 0.2 us per wrapped call).

Each figure is the median over repeats of the mean per step, with the spread (min-max).
The policy is the pure-pursuit follower of :mod:`benchmarks.bench_env`; resets are not timed.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

import mobrob_gym.envs.path_follow as pf
from benchmarks.bench_env import DEFAULT_ID, follow_policy, machine
from mobrob_gym.envs.termination import Termination
from mobrob_gym.envs.tracking import PathTracker

PARTS = (
    "physics",
    "  of which people",
    "odometry",
    "sensors",
    "  of which scanner",
    "localiser",
    "  of which no-scan",
    "  of which predict",
    "  of which update",
    "  of which estimate",
    "tracking",
    "termination",
    "observation",
    "reward",
    "glue",
)


class Timers:
    """Accumulated seconds per part name."""

    def __init__(self) -> None:
        self.total: dict[str, float] = defaultdict(float)

    def wrap(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        total = self.total
        clock = time.perf_counter

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                total[name] += clock() - t0

        timed.__wrapped__ = fn  # type: ignore[attr-defined]
        return timed


def _instrument(env: Any, timers: Timers) -> None:
    """Wrap the parts of the current episode (they are rebuilt at every reset)."""
    ep = env.episode_view  # the episode's live objects
    w = timers.wrap
    ep.world.step_control = w("physics", ep.world.step_control)
    people = getattr(ep.world, "people", None)
    if people is not None:
        people.step = w("  of which people", people.step)
    veh = ep.vehicle
    veh.read_increments = w("odometry", veh.read_increments)
    ep.sensors.read = w("sensors", ep.sensors.read)
    if ep.sensors.scanner is not None:
        sc = ep.sensors.scanner
        sc.read = w("  of which scanner", sc.read)
    loc = ep.localiser
    loc.step = w("localiser", loc.step)
    if hasattr(loc, "_motion_step"):  # MCL's compiled step without a measurement term
        loc._motion_step = w("  of which no-scan", loc._motion_step)
    loc.predict = w("  of which predict", loc.predict)
    loc.update = w("  of which update", loc.update)
    loc.estimate = w("  of which estimate", loc.estimate)


def measure(make: Callable[[], gym.Env], steps: int, repeats: int, seed: int = 0):
    """Per repeat: mean microseconds per step of every part, and of the whole step."""
    env = make()
    base = env.unwrapped
    act = follow_policy(base)
    rng = np.random.default_rng(seed)
    timers = Timers()
    saved_reward = pf.compute_reward
    saved_update = PathTracker.update
    saved_check = Termination.check
    pf.compute_reward = timers.wrap("reward", saved_reward)
    PathTracker.update = timers.wrap("tracking", saved_update)  # type: ignore[method-assign]
    Termination.check = timers.wrap("termination", saved_check)  # type: ignore[method-assign]
    base.observer.observe = timers.wrap("observation", base.observer.observe)
    results: dict[str, list[float]] = defaultdict(list)
    try:
        for r in range(repeats + 1):  # the first repeat warms up
            obs, _ = env.reset(seed=seed + r)
            _instrument(base, timers)
            timers.total.clear()
            t_step = 0.0
            clock = time.perf_counter
            for _ in range(steps):
                a = act(obs, rng)
                t0 = clock()
                obs, _, terminated, truncated, _ = env.step(a)
                t_step += clock() - t0
                if terminated or truncated:  # the reset's own calls are not counted
                    tot = dict(timers.total)
                    obs, _ = env.reset()
                    _instrument(base, timers)
                    timers.total.clear()
                    timers.total.update(tot)
            if r == 0:
                continue
            tot = timers.total
            parts = sum(v for k, v in tot.items() if not k.startswith(" "))  # scanner: in sensors
            tot["glue"] = t_step - parts
            for name in PARTS:
                results[name].append(1e6 * tot.get(name, 0.0) / steps)
            results["step"].append(1e6 * t_step / steps)
    finally:
        pf.compute_reward = saved_reward
        PathTracker.update = saved_update  # type: ignore[method-assign]
        Termination.check = saved_check  # type: ignore[method-assign]
        env.close()
    return results


def table(results: dict[str, list[float]]) -> str:
    step = statistics.median(results["step"])
    lines = [
        f"| {'part':<20} | {'us / step':>22} | {'share':>6} |",
        f"|{'-' * 22}|{'-' * 24}|{'-' * 8}|",
    ]
    for name in (*PARTS, "step"):
        v = results[name]
        med = statistics.median(v)
        label = "whole step" if name == "step" else name
        lines.append(
            f"| {label:<20} | {med:8.1f} [{min(v):5.1f}-{max(v):6.1f}] | {100 * med / step:5.1f}% |"
        )
    lines.append(f"\n{1e6 / step:,.0f} steps/s from the median step")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env-id", default=DEFAULT_ID, help="e.g. mobrob_gym/PathFollow-v1")
    ap.add_argument("--vehicle", default="differential")
    ap.add_argument("--localiser", default="mcl")
    ap.add_argument("--steps", type=int, default=2000, help="steps per repeat")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    print(f"bench_step_parts: {machine()}")
    print(
        f"{args.env_id}, {args.vehicle} / {args.localiser}: {args.steps} steps x "
        f"{args.repeats} repeats, median [min-max] of the mean per step\n"
    )
    res = measure(
        lambda: gym.make(args.env_id, vehicle=args.vehicle, localiser=args.localiser),
        args.steps,
        args.repeats,
    )
    print(table(res))


if __name__ == "__main__":
    main()

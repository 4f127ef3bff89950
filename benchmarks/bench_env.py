"""Environment speed: steps per second in one process, for the default config and every
vehicle x localiser, with and without the cost of resets.

Run::

    .venv/bin/python -m benchmarks.bench_env                 # full table
    .venv/bin/python -m benchmarks.bench_env --quick         # fewer steps and repeats
    .venv/bin/python -m benchmarks.bench_env --default-only  # just the default env
    .venv/bin/python -m benchmarks.bench_env --policy random # random actions (short episodes)
    .venv/bin/python -m benchmarks.bench_env --default-only --env-id mobrob_gym/PathFollow-v1
    .venv/bin/python -m benchmarks.bench_env --compare-v1    # v0 and v1 defaults, interleaved
    .venv/bin/python -m benchmarks.bench_env --compare-v1 --reset-only  # what a reset costs
    .venv/bin/python -m benchmarks.bench_env --world-parts   # build_world_parts at reset

``--compare-v1`` runs the v0 and the v1 default alternately, repeat by repeat (so both see the
same machine load), prints both rows and the v1/v0 ratios, then times ``--resets`` resets
of each, every one with a new seed, against its mean step, in one process: the mean reset
over the mean step is what a reset costs in steps (:func:`reset_cost`; issue 18's measure,
its target at most 10 steps on v1's default).

Each configuration runs ``--steps`` control steps per repeat, ``--repeats`` times, in this one
process, one after the other (a warm-up repeat first). Only the env's own calls are timed
(``reset`` and ``step``); the policy's time is not counted. Reported per configuration:

- ``steps/s (no resets)``: steps divided by the time spent in ``step`` alone;
- ``steps/s (with resets)``: steps divided by the time in ``step`` plus ``reset``, episodes
  as they come (an episode ends on success, collision, leaving the corridor, a lost belief, or
  the 1000-step time limit), i.e. what a training loop sees;
- ``reset [ms]`` and the mean episode length [steps].

Every figure is the median over repeats with the spread (min-max). The default policy
(``follow``) is a simple pure-pursuit controller on the observation (it steers toward the
path point 1 m ahead), so episodes are typical of a trained policy's; ``random`` samples
uniform actions (the robot soon leaves the corridor: many resets).
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import mobrob_gym  # noqa: F401  (registers the ids)
from mobrob_gym.envs.path_follow import PathFollowEnv

VEHICLES = ("differential", "tricycle_front", "tricycle_rear", "ackermann")
LOCALISERS = ("mcl", "ekf", "odometry", "oracle")
DEFAULT_ID = "mobrob_gym/PathFollow-v0"
V1_ID = "mobrob_gym/PathFollow-v1"


def follow_policy(env: PathFollowEnv) -> Callable[[np.ndarray, np.random.Generator], np.ndarray]:
    """Pure pursuit on the observation: steer toward the path point ~1 m ahead, speed 0.7."""
    fields = env.observation_layout.fields["path_ahead"]
    k = min(3, fields.size // 2 - 1)  # the 4th point ahead (1 m at the default spacing)
    ix = fields.start + 2 * k
    sign = -1.0 if env.vehicle_spec.kind == "tricycle_rear" else 1.0  # steers the other way

    def act(obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        bearing = math.atan2(float(obs[ix + 1]), float(obs[ix]))
        turn = sign * min(max(1.5 * bearing, -1.0), 1.0)
        return np.array([0.7, turn], dtype=np.float32)

    return act


def random_policy(env: PathFollowEnv) -> Callable[[np.ndarray, np.random.Generator], np.ndarray]:
    """Uniform actions in [-1, 1]^2 from the benchmark's own Generator."""

    def act(obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, 2).astype(np.float32)

    return act


POLICIES = {"follow": follow_policy, "random": random_policy}


@dataclass
class RunStats:
    """One repeat: steps, seconds in step() and reset(), resets, episodes finished."""

    steps: int
    t_step: float  # [s]
    t_reset: float  # [s]
    resets: int
    episodes: int


def run_env(env: gym.Env, policy: str, steps: int, seed: int) -> RunStats:
    """``steps`` env steps with ``policy``, resetting when an episode ends; only env calls timed."""
    base: PathFollowEnv = env.unwrapped  # type: ignore[assignment]
    act = POLICIES[policy](base)
    rng = np.random.default_rng(seed)
    clock = time.perf_counter
    t0 = clock()
    obs, _ = env.reset(seed=seed)
    t_reset = clock() - t0
    resets, episodes, t_step = 1, 0, 0.0
    for _ in range(steps):
        a = act(obs, rng)
        t0 = clock()
        obs, _, terminated, truncated, _ = env.step(a)
        t_step += clock() - t0
        if terminated or truncated:
            episodes += 1
            t0 = clock()
            obs, _ = env.reset()
            t_reset += clock() - t0
            resets += 1
    return RunStats(steps, t_step, t_reset, resets, episodes)


def measure(
    make: Callable[[], gym.Env], policy: str, steps: int, repeats: int, seed: int = 0
) -> dict[str, list[float]]:
    """Repeat :func:`run_env` (after one short warm-up) and collect the figures per repeat."""
    env = make()
    run_env(env, policy, max(50, steps // 10), seed + 1000)  # warm-up (imports, caches)
    out: dict[str, list[float]] = {"no_resets": [], "with_resets": [], "reset_ms": [], "ep_len": []}
    for r in range(repeats):
        s = run_env(env, policy, steps, seed + r)
        out["no_resets"].append(s.steps / s.t_step)
        out["with_resets"].append(s.steps / (s.t_step + s.t_reset))
        out["reset_ms"].append(1e3 * s.t_reset / s.resets)
        out["ep_len"].append(s.steps / max(s.episodes, 1))
    env.close()
    return out


def fmt(values: Sequence[float], digits: int = 0) -> str:
    """``median [min-max]``."""
    med = statistics.median(values)
    return f"{med:,.{digits}f} [{min(values):,.{digits}f}-{max(values):,.{digits}f}]"


def machine() -> str:
    """A one-line description of the machine and the versions."""
    import os

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (
        f"{os.cpu_count()} cores, {cpu}; Python {platform.python_version()}, numpy {np.__version__}"
    )


def table(rows: list[tuple[str, dict[str, list[float]]]]) -> str:
    head = (
        f"| {'config':<28} | {'steps/s (no resets)':>24} | {'steps/s (with resets)':>24} | "
        f"{'reset [ms]':>18} | {'episode [steps]':>15} |"
    )
    lines = [head, "|" + "|".join("-" * (len(c) + 0) for c in head.split("|")[1:-1]) + "|"]
    for name, m in rows:
        lines.append(
            f"| {name:<28} | {fmt(m['no_resets']):>24} | {fmt(m['with_resets']):>24} | "
            f"{fmt(m['reset_ms'], 1):>18} | {statistics.median(m['ep_len']):>15.0f} |"
        )
    return "\n".join(lines)


def reset_cost(env_id: str, resets: int, seed: int = 0) -> tuple[float, float]:
    """``(mean reset [ms], mean step [ms])`` of ``env_id``: ``resets`` resets with different
    seeds (``seed``, ``seed + 1``, ...; as a trainer's resets each draw a new episode, so no
    per-seed cache hits), each followed by up to 20 steps of the follow policy, in one
    process (the step time is the mean over all those steps), after two untimed warm-up
    episodes of up to 20 steps. The ratio of the two is what a reset costs in steps."""
    env = gym.make(env_id)
    act = follow_policy(env.unwrapped)
    rng = np.random.default_rng(seed)
    clock = time.perf_counter
    for w in range(2):  # warm-up, untimed: the imports and every kernel's first call (a
        # kernel's first call in a process loads it from numba's cache, 0.1-1 s in all, which
        # would otherwise land in the first timed steps)
        obs, _ = env.reset(seed=seed + 10_000 + w)
        for _ in range(20):
            obs, _, terminated, truncated, _ = env.step(act(obs, rng))
            if terminated or truncated:
                break
    t_resets, t_steps, steps = 0.0, 0.0, 0
    for k in range(resets):
        t0 = clock()
        obs, _ = env.reset(seed=seed + k)
        t_resets += clock() - t0
        for _ in range(20):
            a = act(obs, rng)
            t0 = clock()
            obs, _, terminated, truncated, _ = env.step(a)
            t_steps += clock() - t0
            steps += 1
            if terminated or truncated:
                break
    env.close()
    return 1e3 * t_resets / max(resets, 1), 1e3 * t_steps / max(steps, 1)


def compare_v1(policy: str, steps: int, repeats: int, resets: int) -> None:
    """v0 and v1 defaults interleaved (see the module docstring)."""
    ids = {"v0": DEFAULT_ID, "v1": V1_ID}
    if steps == 0:  # --reset-only
        return print_reset_costs(ids, resets)
    figures: dict[str, dict[str, list[float]]] = {}
    for r in range(repeats):
        for name, env_id in ids.items():
            m = measure(lambda e=env_id: gym.make(e), policy, steps, 1, seed=r)
            acc = figures.setdefault(name, {k: [] for k in m})
            for k, v in m.items():
                acc[k] += v
    print(table([(f"{name} default ({ids[name]})", m) for name, m in figures.items()]))
    med = {n: {k: statistics.median(v) for k, v in m.items()} for n, m in figures.items()}
    print(
        f"\nv1 / v0: steps/s (no resets) {med['v1']['no_resets'] / med['v0']['no_resets']:.2f}, "
        f"(with resets) {med['v1']['with_resets'] / med['v0']['with_resets']:.2f}"
    )
    print_reset_costs(ids, resets)


def print_reset_costs(ids: dict[str, str], resets: int) -> None:
    """One line per env id: :func:`reset_cost` and the reset's cost in steps."""
    for name, env_id in ids.items():
        reset_ms, step_ms = reset_cost(env_id, resets)
        print(
            f"{name}: reset {reset_ms:.2f} ms (mean of {resets} resets, each a new seed), mean "
            f"step {step_ms:.3f} ms: a reset costs {reset_ms / step_ms:.1f} steps"
        )


def world_parts_cost(episodes: int = 20) -> None:
    """Median time of ``build_world_parts(REALISTIC, ...)`` [ms] on the corridor and rooms maps
    of ``episodes`` random tracks (the v1 default's reset draws one per episode)."""
    from mobrob_gym.envs.env_config import make_env_config
    from mobrob_gym.envs.episode import build_track
    from mobrob_gym.world.maps import make_map
    from mobrob_gym.world.realism import REALISTIC, build_world_parts

    cfg = make_env_config()
    for kind in ("corridor", "rooms"):
        times = []
        for seed in range(-1, episodes):  # seed -1: warm-up
            rng = np.random.default_rng(seed + 1)
            path = build_track(cfg, 0.3, rng)
            world_map = make_map(kind, path, rng, wall_distance=cfg.map.wall_distance)
            t0 = time.perf_counter()
            build_world_parts(REALISTIC, world_map, path, np.random.default_rng(seed + 100),
                              path.point_at(0.0), path_clearance=cfg.map.wall_distance)  # fmt: skip
            if seed >= 0:
                times.append(time.perf_counter() - t0)
        print(f"build_world_parts, {kind}: median {1e3 * statistics.median(times):.1f} ms")


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=None, help="steps per repeat")
    ap.add_argument("--repeats", type=int, default=None, help="repeats per configuration")
    ap.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    ap.add_argument("--default-only", action="store_true", help="only the default env")
    ap.add_argument("--policy", choices=sorted(POLICIES), default="follow")
    ap.add_argument("--env-id", default=DEFAULT_ID, help="the env id of the default row")
    ap.add_argument("--compare-v1", action="store_true", help="v0 and v1 defaults, interleaved")
    ap.add_argument("--resets", type=int, default=40, help="seeded resets timed (--compare-v1)")
    ap.add_argument("--world-parts", action="store_true", help="time build_world_parts")
    ap.add_argument(
        "--reset-only", action="store_true", help="with --compare-v1: only the reset's cost"
    )
    args = ap.parse_args(argv)
    if args.world_parts:
        world_parts_cost()
        return
    steps = args.steps or (1000 if args.quick else 4000)
    repeats = args.repeats or (3 if args.quick else 5)
    print(f"bench_env: {machine()}")
    print(f"policy {args.policy}, {steps} steps x {repeats} repeats; median [min-max]\n")
    if args.compare_v1:
        compare_v1(args.policy, 0 if args.reset_only else steps, repeats, args.resets)
        return
    rows = [
        (
            f"default ({args.env_id.split('/')[-1]})",
            measure(lambda: gym.make(args.env_id), args.policy, steps, repeats),
        )
    ]
    print(table(rows), flush=True)
    if args.default_only:
        return
    for vehicle in VEHICLES:
        for loc in LOCALISERS:
            rows.append(
                (
                    f"{vehicle} / {loc}",
                    measure(
                        lambda v=vehicle, l=loc: gym.make(DEFAULT_ID, vehicle=v, localiser=l),
                        args.policy,
                        steps,
                        repeats,
                    ),
                )
            )
            print(f"  {vehicle} / {loc} done", flush=True)
    print()
    print(table(rows))


if __name__ == "__main__":
    main()

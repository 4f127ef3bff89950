"""Memory: resident memory (RSS) of one env, and its growth over many steps.

Run::

    .venv/bin/python -m benchmarks.bench_memory                  # 100,000 steps (a minute or so)
    .venv/bin/python -m benchmarks.bench_memory --steps 1000000  # the issue's 1e6-step check

Reports the RSS of the bare interpreter with the package imported, the RSS added by making
and resetting one default env (its map, likelihood field, particles, pymunk space), then the
RSS after a warm-up of ``--warmup`` steps and at every tenth of the run, episodes as they come
(the pure-pursuit follower of :mod:`benchmarks.bench_env`, resets included: random tracks build
a new map, field and world at every reset). Growth is end minus post-warm-up RSS, also per
million steps. ``tracemalloc`` is not used (it would slow the run tenfold); RSS comes from
``/proc/self/statm`` (Linux) or ``resource.getrusage`` (peak, elsewhere).
"""

from __future__ import annotations

import argparse
import gc
import os
import resource
import time
from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from benchmarks.bench_env import DEFAULT_ID, follow_policy, machine


def rss_mib() -> float:
    """Current resident set size [MiB] (peak RSS where /proc is missing)."""
    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100_000, help="steps after the warm-up")
    ap.add_argument("--warmup", type=int, default=5_000, help="steps before the baseline RSS")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    print(f"bench_memory: {machine()}")
    gc.collect()
    base_rss = rss_mib()
    env = gym.make(DEFAULT_ID)
    obs, _ = env.reset(seed=args.seed)
    one_env = rss_mib() - base_rss
    act = follow_policy(env.unwrapped)
    rng = np.random.default_rng(args.seed)
    episodes = 0

    def run(n: int) -> None:
        nonlocal obs, episodes
        for _ in range(n):
            obs, _, terminated, truncated, _ = env.step(act(obs, rng))
            if terminated or truncated:
                episodes += 1
                obs, _ = env.reset()

    run(args.warmup)
    gc.collect()
    start = rss_mib()
    print(f"interpreter + package: {base_rss:.1f} MiB; one env made and reset: +{one_env:.1f} MiB")
    print(f"after {args.warmup:,} warm-up steps: {start:.1f} MiB\n")
    print(f"| {'steps':>10} | {'RSS [MiB]':>9} | {'growth [MiB]':>12} | {'episodes':>8} |")
    print(f"|{'-' * 12}|{'-' * 11}|{'-' * 14}|{'-' * 10}|")
    t0 = time.perf_counter()
    chunk = max(1, args.steps // 10)
    done = 0
    while done < args.steps:
        n = min(chunk, args.steps - done)
        run(n)
        done += n
        now = rss_mib()
        print(f"| {done:>10,} | {now:>9.1f} | {now - start:>+12.2f} | {episodes:>8,} |", flush=True)
    wall = time.perf_counter() - t0
    end = rss_mib()
    growth = end - start
    print(
        f"\ngrowth {growth:+.2f} MiB over {args.steps:,} steps ({growth * 1e6 / args.steps:+.2f} "
        f"MiB per million steps), {episodes:,} episodes, {args.steps / wall:,.0f} steps/s"
    )
    env.close()


if __name__ == "__main__":
    main()

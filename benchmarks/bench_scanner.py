"""Range-scanner cost: compiled vs numpy vs pymunk ray casting, per scan, for 8, 16 and 32 beams.

Run::

    .venv/bin/python -m benchmarks.bench_scanner [--repeats 7] [--scans 2000] [--track NAME]

Builds a corridor map (walls 1 m from the centre line) around a named track, draws poses
uniformly from its free space, and times ``RangeScanner.scan_true`` (noise-free, one pose per
call) for each backend and beam count, plus ``scan`` (noise and dropout included) and the
batched ``scan_exact`` per pose. Prints microseconds per scan: the median over repeats and
the spread (min-max) across repeats, all in one process. Max range 4 m.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from mobrob_gym.paths import make_track
from mobrob_gym.sensors import RangeScanner, RangeScannerConfig
from mobrob_gym.world.maps import corridor_map


def _per_call(fn, poses: np.ndarray, repeats: int) -> list[float]:
    """Microseconds per call of ``fn(pose)`` over ``poses``, once per repeat."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for p in poses:
            fn(p)
        out.append((time.perf_counter() - t0) / len(poses) * 1e6)
    return out


def _line(label: str, times: list[float]) -> str:
    return (
        f"{label:34s} {statistics.median(times):8.2f} us  "
        f"(spread {min(times):.2f}-{max(times):.2f})"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--scans", type=int, default=2000)
    ap.add_argument("--track", default="figure_eight")
    args = ap.parse_args(argv)
    world_map = corridor_map(make_track(args.track), 1.0)
    rng = np.random.default_rng(0)
    xy = world_map.free_space_sample(rng, args.scans)
    poses = np.column_stack((xy, rng.uniform(-np.pi, np.pi, args.scans)))
    print(
        f"corridor map of {args.track!r}: {world_map.walls.shape[0]} walls, "
        f"{args.scans} poses, {args.repeats} repeats"
    )
    for n_beams in (8, 16, 32):
        print(f"-- {n_beams} beams")
        for backend in ("compiled", "numpy", "pymunk"):
            sc = RangeScanner(RangeScannerConfig(n_beams=n_beams, backend=backend), world_map)
            sc.scan_true(poses[0])  # warm the cell cache / space
            print(_line(f"{backend} scan_true", _per_call(sc.scan_true, poses, args.repeats)))
        sc = RangeScanner(RangeScannerConfig(n_beams=n_beams, dropout_prob=0.01), world_map)
        noise_rng = np.random.default_rng(1)
        print(
            _line(
                "default (compiled) scan (noise, dropout)",
                _per_call(lambda p, sc=sc, g=noise_rng: sc.scan(p, g), poses, args.repeats),
            )
        )
        batch = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            sc.scan_exact(poses)
            batch.append((time.perf_counter() - t0) / len(poses) * 1e6)
        print(_line("scan_exact (numpy batch, per pose)", batch))


if __name__ == "__main__":
    main()

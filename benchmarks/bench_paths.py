"""Path projection cost: hinted single-point projection on short and long tracks, vs no hint.

Run::

    .venv/bin/python -m benchmarks.bench_paths [--repeats 7] [--calls 2000]

For each track (short named ones and long generated ones of each segment kind), draws points
near the centre line (lateral spread 0.3 m) and times, per call, in one process:

- ``project(p, s_hint)``: one point, hint within 0.2 m of its true arc length (the env's
  per-step call; searches +-``search_window`` = 2 m, so it should not grow with the length);
- ``project(p)``: one point, no hint (global search);
- ``project(P)`` for 1,000 points at once, no hint, per point;
- ``point_at(s)`` for 10 look-ahead arc lengths, per call.

Prints microseconds: the median over repeats and the spread (min-max) across repeats.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from mobrob_gym.paths import Path, make_track, random_polyline_track, random_track, spline_path


def _tracks() -> list[tuple[str, Path]]:
    rng = np.random.default_rng(0)
    angles = np.linspace(0.0, 2 * np.pi, 200, endpoint=False)
    radius = 80.0 + 3.0 * np.sin(7 * angles)
    loop = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    big = (-200.0, -200.0, 200.0, 200.0)
    return [
        ("square (lines)", make_track("square")),
        ("circle (arcs)", make_track("circle")),
        ("figure_eight (lines+arcs)", make_track("figure_eight")),
        ("slalom (spline)", make_track("slalom")),
        ("random polyline 1 km", random_polyline_track(rng, length=1000.0, bounds=big)),
        ("random lines+arcs 1 km", random_track(rng, length=1000.0, bounds=big)),
        ("closed spline ~500 m", spline_path(loop, closed=True)),
    ]


def _per_call(fn: Callable[[int], object], n: int, repeats: int) -> list[float]:
    """Microseconds per call of ``fn(i)`` for i in range(n), once per repeat."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(n):
            fn(i)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return out


def _cell(times: list[float]) -> str:
    return f"{statistics.median(times):8.2f} ({min(times):.2f}-{max(times):.2f})"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--calls", type=int, default=2000)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(1)
    n, reps = args.calls, args.repeats
    head = (
        f"{'track':28s} {'length':>8s} {'segs':>5s} | {'hint [us]':>22s} | "
        f"{'no hint [us]':>22s} | {'1000 pts [us/pt]':>22s} | {'point_at(10) [us]':>22s}"
    )
    print(f"median (min-max) over {reps} repeats of {n} calls; numpy {np.__version__}")
    print(head)
    print("-" * len(head))
    for label, path in _tracks():
        s = rng.uniform(0.0, path.length, n)
        pts = path.point_at(s) + rng.normal(0.0, 0.3, (n, 2))
        hints = (s + rng.uniform(-0.2, 0.2, n)).tolist()
        ahead = s[:, None] + 0.3 * np.arange(1, 11)
        proj, at = path.project, path.point_at
        hinted = _per_call(lambda i, f=proj, p=pts, h=hints: f(p[i], s_hint=h[i]), n, reps)
        n_free = max(20, n // 20)
        free = _per_call(lambda i, f=proj, p=pts: f(p[i]), n_free, reps)
        batch = []
        for _ in range(reps):
            t0 = time.perf_counter()
            path.project(pts[:1000])
            batch.append((time.perf_counter() - t0) / min(1000, n) * 1e6)
        look = _per_call(lambda i, f=at, a=ahead: f(a[i]), n, reps)
        print(
            f"{label:28s} {path.length:8.1f} {len(path.segments):5d} | {_cell(hinted)} | "
            f"{_cell(free)} | {_cell(batch)} | {_cell(look)}"
        )


if __name__ == "__main__":
    main()

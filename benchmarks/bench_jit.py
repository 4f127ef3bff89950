"""What numba costs and what it pays: start-up (cold and warm cache) and each kernel vs numpy.

Run::

    .venv/bin/python -m benchmarks.bench_jit [--repeats 5] [--starts 3]

1. **Start-up**, each in a fresh interpreter (``--starts`` times, median and spread): the time
   to ``import mobrob_gym``, make the default env, reset it and take one step, (a) with an
   empty numba cache (a fresh ``NUMBA_CACHE_DIR``: every kernel compiles, as on a fresh
   clone's first run), (b) with that cache filled (every later process), and (c) the same
   steps with ``NUMBA_DISABLE_JIT=1`` (no compilation; the kernels run as slow Python, so only
   the start-up is comparable), plus the bare ``import numba``; the cold row also counts the
   kernel compilations that the first-run message reported (its ``[k/n] compiled`` lines on
   stderr). Then the warm-up entry point (``python -m mobrob_gym.warm``, what ``make test`` and
   ``make demo`` run first) on a fresh cache, and the start-up right after it.
2. **Per call**, in this process: each compiled kernel against the numpy code it replaced
   (kept as the tests' references), on the default env's sizes (300 particles, 16 beams).
3. **Break-even**: the steps after which the cold compile has paid for itself, from the
   per-step saving of the whole env (``bench_env`` measures that) given with ``--saving-us``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import numpy as np

_START = r"""
import time
t0 = time.perf_counter()
import numpy as np, gymnasium as gym, mobrob_gym
t1 = time.perf_counter()
env = gym.make("mobrob_gym/PathFollow-v0")
env.reset(seed=0)
env.step(np.array([0.5, 0.0], dtype=np.float32))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


_COMPILED: list[int] = []  # kernel compilations reported by each _start, in order


def _start(env: dict[str, str]) -> tuple[float, float]:
    env = {k: v for k, v in env.items() if k != "MOBROB_GYM_QUIET_JIT"}
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", _START],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    _COMPILED.append(out.stderr.count("] compiled "))
    a, b = (float(v) for v in out.stdout.split())
    return a, b


def _fmt(values: list[float], unit: str = "s", digits: int = 2) -> str:
    med, lo, hi = statistics.median(values), min(values), max(values)
    return f"{med:.{digits}f} {unit} [{lo:.{digits}f}-{hi:.{digits}f}]".replace("  ", " ")


def startup(starts: int) -> None:
    print("| start-up (fresh interpreter) | import [s] | make + reset + step [s] | total [s] |")
    print("|---|---|---|---|")
    base = dict(os.environ)
    for label, extra, fresh in (
        ("cold numba cache (compiles {n} kernels)", {}, True),
        ("warm numba cache", {}, False),
        ("NUMBA_DISABLE_JIT=1", {"NUMBA_DISABLE_JIT": "1"}, False),
    ):
        imp, run = [], []
        del _COMPILED[:]
        with tempfile.TemporaryDirectory() as cache:
            env = {**base, "NUMBA_CACHE_DIR": cache, **extra}
            if not fresh:
                _start(env)  # fill the cache first
            for _ in range(starts):
                if fresh:
                    with tempfile.TemporaryDirectory() as c2:
                        a, b = _start({**env, "NUMBA_CACHE_DIR": c2})
                else:
                    a, b = _start(env)
                imp.append(a)
                run.append(b)
        tot = [a + b for a, b in zip(imp, run, strict=True)]
        label = label.format(n=max(_COMPILED[-starts:], default=0))
        print(f"| {label} | {_fmt(imp)} | {_fmt(run)} | {_fmt(tot)} |")
    t = []
    for _ in range(starts):
        out = subprocess.run(
            [sys.executable, "-c", "import time; t=time.perf_counter(); import numba; "
             "print(time.perf_counter()-t)"],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        t.append(float(out.stdout))
    print(f"| bare `import numba` | {_fmt(t)} | | |")
    with tempfile.TemporaryDirectory() as cache:
        env = {**base, "NUMBA_CACHE_DIR": cache}
        env.pop("MOBROB_GYM_QUIET_JIT", None)
        t0 = time.perf_counter()
        out = subprocess.run(
            [sys.executable, "-m", "mobrob_gym.warm", "--steps", "1"],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        warm_s = time.perf_counter() - t0
        n = out.stderr.count("] compiled ")
        a, b = _start(env)
    print(f"| `python -m mobrob_gym.warm`, fresh cache ({n} compilations) | | | {warm_s:.2f} s |")
    print(f"| start-up right after it | {a:.2f} s | {b:.2f} s | {a + b:.2f} s |")


def _us(fn: Callable[[], object], repeats: int, number: int = 2000) -> list[float]:
    fn()
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out.append((time.perf_counter() - t0) / number * 1e6)
    return out


def kernels(repeats: int) -> None:
    from mobrob_gym.localisation import mcl_kernels as K
    from mobrob_gym.localisation.likelihood_field import LikelihoodField
    from mobrob_gym.paths import make_track
    from mobrob_gym.sensors import RangeScanner, RangeScannerConfig
    from mobrob_gym.world.kinematics import advance_poses
    from mobrob_gym.world.maps import corridor_map

    rng = np.random.default_rng(0)
    m = corridor_map(make_track("figure_eight"), 1.0)
    xy = m.free_space_sample(rng, 1)[0]
    pose = np.array([xy[0], xy[1], 0.3])
    n = 300
    p = np.column_stack([rng.normal(xy[0], 0.05, n), rng.normal(xy[1], 0.05, n),
                         rng.normal(0.3, 0.02, n)])  # fmt: skip
    w = rng.random(n)
    w /= w.sum()
    rows: list[tuple[str, list[float], list[float]]] = []

    comp = RangeScanner(RangeScannerConfig(backend="compiled"), m)
    nump = RangeScanner(RangeScannerConfig(backend="numpy"), m)
    rows.append(("scanner cast (16 beams)", _us(lambda: comp.scan_true(pose), repeats),
                 _us(lambda: nump.scan_true(pose), repeats)))  # fmt: skip

    field = LikelihoodField(m.walls, m.bounds, max_range=4.0)
    r = comp.scan_true(pose)
    a = comp.beam_angles
    bx, by = r * np.cos(a), r * np.sin(a)
    ny, nx = field.shape
    out = np.empty(n)
    scan = (np.cos(a), np.sin(a), np.inf, np.empty(a.size), np.empty(a.size), *field.origin,
            1.0 / field.resolution, nx, ny, field.log_table)  # mcl_kernels.ScanTables  # fmt: skip

    def scan_numpy() -> np.ndarray:  # the (N, B) reference expression
        c, s = np.cos(p[:, 2:3]), np.sin(p[:, 2:3])
        ex = p[:, 0:1] + c * bx - s * by
        ey = p[:, 1:2] + s * bx + c * by
        ix = np.clip(((ex - field.origin[0]) / field.resolution).astype(np.int64), 0, nx - 1)
        iy = np.clip(((ey - field.origin[1]) / field.resolution).astype(np.int64), 0, ny - 1)
        return field.log_table[iy * nx + ix].sum(axis=1)

    rows.append(("scan log-likelihood (N 300, B 16)",
                 _us(lambda: K.scan_loglik(p, bx, by, scan, out), repeats),
                 _us(scan_numpy, repeats)))  # fmt: skip

    prior = np.log(w)
    ll = rng.normal(-30, 5, n)
    lw, ww = np.empty(n), np.empty(n)

    def norm_numpy() -> float:
        x = prior + ll
        top = x.max()
        e = np.exp(x - top)
        tot = e.sum()
        x -= top + math.log(tot)
        e /= tot
        return float(1.0 / (e @ e))

    rows.append(("normalise + ESS (N 300)", _us(lambda: K.combine_normalise(prior, ll, 1.0, lw, ww),
                                                repeats), _us(norm_numpy, repeats)))  # fmt: skip

    mean, cov = np.empty(3), np.empty((3, 3))

    def stats_numpy() -> np.ndarray:
        xy_ = (w @ p[:, :2]) / w.sum()
        th = math.atan2(float(w @ np.sin(p[:, 2])), float(w @ np.cos(p[:, 2])))
        dev = p - np.array([xy_[0], xy_[1], th])
        dev[:, 2] = (dev[:, 2] + math.pi) % (2 * math.pi) - math.pi
        return (dev.T * w) @ dev / w.sum()

    rows.append(("mean pose + covariance (N 300)",
                 _us(lambda: (K.weighted_mean_pose(p, w, mean), K.second_moment(p, w, mean, cov)),
                     repeats), _us(stats_numpy, repeats)))  # fmt: skip

    idx = np.empty(n, dtype=np.int64)

    def pick_numpy() -> np.ndarray:
        cum = np.cumsum(w)
        cum[-1] = 1.0
        return np.searchsorted(cum, (0.5 + np.arange(n)) / n, side="right")

    pick = _us(lambda: K.systematic_pick(w, 0.5, idx), repeats)
    rows.append(("systematic resampling (N 300)", pick, _us(pick_numpy, repeats)))
    d_f, d_t = rng.normal(0, 0.01, n), rng.normal(0, 0.01, n)
    adv = np.empty_like(p)

    def advance_numpy() -> np.ndarray:
        th = p[:, 2] + d_t
        o = np.empty_like(p)
        o[:, 0] = p[:, 0] + d_f * np.cos(th)
        o[:, 1] = p[:, 1] + d_f * np.sin(th)
        o[:, 2] = (th + math.pi) % (2 * math.pi) - math.pi
        return o

    rows.append(("motion update (N 300)", _us(lambda: advance_poses(p, d_f, d_t, adv), repeats),
                 _us(advance_numpy, repeats)))  # fmt: skip

    print("\n| kernel | compiled [us] | numpy [us] | numpy / compiled |")
    print("|---|---|---|---|")
    total_c = total_n = 0.0
    for label, c, nmp in rows:
        mc, mn = statistics.median(c), statistics.median(nmp)
        total_c += mc
        total_n += mn
        print(f"| {label} | {_fmt(c, '', 1)} | {_fmt(nmp, '', 1)} | {mn / mc:.1f}x |")
    print(f"| **sum** | {total_c:.1f} | {total_n:.1f} | {total_n / total_c:.1f}x |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="timing repeats per kernel")
    ap.add_argument("--starts", type=int, default=3, help="fresh interpreters per start-up row")
    ap.add_argument("--skip-startup", action="store_true", help="only the per-call table")
    args = ap.parse_args(argv)
    if not args.skip_startup:
        startup(args.starts)
    kernels(args.repeats)


if __name__ == "__main__":
    main()

"""What ``import mobrob_gym`` costs, against the libraries it cannot do without.

Run::

    .venv/bin/python -m benchmarks.bench_import [--rounds 7] [--quick]

Each row runs in a fresh interpreter and times, inside it, what the row names (the
interpreter's own start-up is left out):

- **reference**: ``import gymnasium, numpy, pymunk, numba``, the floor: the package needs them;
- the reference plus numba's CPU target, which numba loads when a process calls its first
  kernel, cached or not (``numba.np.arraymath`` and friends, and ``scipy.linalg`` for its BLAS
  check): the floor of any first ``step``, not the package's import;
- ``import mobrob_gym``: registers the ids (what every CLI call and every vector-env worker
  pays before it does anything);
- ``import mobrob_gym`` + ``gym.make`` + ``reset`` + one ``step``, on ``-v0`` and on ``-v1``
  (warm numba cache: the cache is filled before the first round).

Byte code is written as a user's Python writes it (``PYTHONDONTWRITEBYTECODE`` is dropped), so
the rounds time the import, not the compilation of the package's sources.

The rows are interleaved (one of each per round, ``--rounds`` rounds) so that a change in the
machine's load hits them alike; the table gives the median [min-max] and each median's ratio to
the reference's (issue 18's target: at most 2x). The last column lists the heavy packages
(scipy's sub-packages beyond the ``scipy.linalg`` that numba itself imports at its first kernel,
pygame, matplotlib, torch) the row left in ``sys.modules``: none should be there.
``python -X importtime -c "import mobrob_gym"`` shows where the rest goes.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from collections.abc import Sequence

HEAVY = ("scipy", "pygame", "matplotlib", "torch")
# numba imports scipy.linalg (and scipy's own base modules) when it loads its first kernel
# (numba.np.arraymath checks for BLAS): not the package's doing.
NUMBA_SCIPY = {"scipy", "scipy.linalg", "scipy._lib", "scipy.__config__", "scipy.version",
               "scipy._distributor_init", "scipy._cyutility"}  # fmt: skip

_PROBE = r"""
import json, sys, time
t0 = time.perf_counter()
{body}
dt = time.perf_counter() - t0
heavy = sorted({{".".join(m.split(".")[:2]) for m in sys.modules
                if m.split(".")[0] in {heavy!r}}} - {numba_scipy!r})
print(json.dumps([dt, heavy]))
"""

_STEP = """
import numpy as np, gymnasium as gym, mobrob_gym
env = gym.make("mobrob_gym/PathFollow-{v}", disable_env_checker=True)
env.reset(seed=0)
env.step(np.zeros(env.action_space.shape, dtype=np.float32))
"""

_NUMBA_TARGET = """
import gymnasium, numpy, pymunk, numba
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()  # what numba loads at its first kernel, cached or not
"""

ROWS = {
    "reference: import gymnasium, numpy, pymunk, numba": "import gymnasium, numpy, pymunk, numba",
    "reference + numba's CPU target (loaded at the first kernel)": _NUMBA_TARGET,
    "import mobrob_gym": "import mobrob_gym",
    "import + make + reset + step, v0": _STEP.format(v="v0"),
    "import + make + reset + step, v1": _STEP.format(v="v1"),
}


def probe(body: str) -> tuple[float, list[str]]:
    """(seconds, heavy modules imported) of ``body`` run in a fresh interpreter."""
    code = _PROBE.format(body=body, heavy=HEAVY, numba_scipy=NUMBA_SCIPY)
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as a user's Python: compiled once, to .pyc
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    dt, heavy = json.loads(out.stdout.strip().splitlines()[-1])
    return float(dt), list(heavy)


def measure(rounds: int) -> dict[str, tuple[list[float], list[str]]]:
    """Each row ``rounds`` times, interleaved: {row: (seconds, heavy modules)}."""
    for body in ROWS.values():  # warm the disk caches (files, numba kernels) first
        probe(body)
    res: dict[str, tuple[list[float], list[str]]] = {k: ([], []) for k in ROWS}
    for _ in range(rounds):
        for label, body in ROWS.items():
            dt, heavy = probe(body)
            res[label][0].append(dt)
            res[label][1][:] = heavy
    return res


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="fresh interpreters per row")
    ap.add_argument("--quick", action="store_true", help="3 rounds")
    args = ap.parse_args(argv)
    rounds = 3 if args.quick else args.rounds
    if rounds < 1:
        ap.error("--rounds must be >= 1")
    res = measure(rounds)
    ref = statistics.median(res[next(iter(ROWS))][0])
    print(f"bench_import: {rounds} interleaved rounds, a fresh interpreter each\n")
    print("| what | time [s], median [min-max] | / reference | heavy modules imported |")
    print("|---|---|---|---|")
    for label, (times, heavy) in res.items():
        med = statistics.median(times)
        print(
            f"| {label} | {med:.3f} [{min(times):.3f}-{max(times):.3f}] | {med / ref:.2f}x "
            f"| {', '.join(heavy) or 'none'} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

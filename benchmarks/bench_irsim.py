"""mobrob_gym against IR-SIM, side by side in one process: steps per second.

The reference world is IR-SIM's own (``pip install ir-sim``, the ``dev`` extra pins it): a
differential-drive robot (a 0.2-m disc) with a 16-beam, 360-degree, 5-m ``lidar2d`` in a
10 m x 10 m room with two obstacles, run headless (``irsim.make(..., headless=True)``, no
plotting), driven by uniform random (v, omega) commands from a seeded Generator and reset
when it collides or arrives. It is the world of IR-SIM's ``05lidar_world`` example with the
beam count of mobrob_gym's default scanner. Its physics is kinematic (no contacts, no slip);
mobrob_gym's step also runs pymunk contacts, four sensors, the localiser and the observation
(:mod:`benchmarks.bench_env`), so the ratio is what a user pays per step for that.

Repeats interleave IR-SIM, the v0 default and the v1 default (so all see the same load);
only the environments' own ``step``/``reset`` calls are timed. Printed: each one's steps/s
(with resets, median [min-max] over repeats) and the ratios v0 / IR-SIM and v1 / IR-SIM
(issue 18's target: v1 at least 8x).

    python -m benchmarks.bench_irsim                      # 3 repeats of 2,000 steps
    python -m benchmarks.bench_irsim --steps 500 --repeats 2
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmarks.bench_env import DEFAULT_ID, V1_ID, fmt, machine, measure

#: IR-SIM's world: its 05lidar_world example, 16 beams over 360 degrees
WORLD_YAML = """\
world:
  height: 10                     # [m]
  width: 10                      # [m]
  step_time: 0.1                 # [s]
  sample_time: 0.1               # [s]
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'
robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [9, 9, 0]
    sensors:
      - name: 'lidar2d'
        range_min: 0
        range_max: 5             # [m]
        angle_range: 6.2832      # [rad]
        number: 16
        noise: False
obstacle:
  - shape: {name: 'circle', radius: 1.0}
    state: [5, 5, 0]
  - shape: {name: 'rectangle', length: 1.5, width: 1.2}
    state: [6, 2, 1]
  - shape: {name: 'linestring', vertices: [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]}
    state: [0, 0, 0]
"""


def make_irsim(folder: Path) -> Any:
    """IR-SIM's env on :data:`WORLD_YAML`, headless; raises ``SystemExit`` with the install
    command when IR-SIM is missing."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        import irsim
    except ImportError as exc:
        raise SystemExit(
            "bench_irsim needs IR-SIM: pip install -c constraints.txt ir-sim (the dev extra)"
        ) from exc
    path = folder / "bench_irsim_world.yaml"
    path.write_text(WORLD_YAML)
    return irsim.make(str(path), headless=True, log_level="ERROR")


def run_irsim(env: Any, steps: int, seed: int) -> tuple[float, float]:
    """``steps`` IR-SIM steps with uniform random (v [m/s] in [0, 1], omega [rad/s] in [-1, 1])
    commands, reset on collision or arrival; returns steps/s over the env's own calls,
    (without the resets, with them)."""
    rng = np.random.default_rng(seed)
    robot = env.robot
    clock, t_step, t_reset = time.perf_counter, 0.0, 0.0
    t0 = clock()
    env.reset()
    t_reset += clock() - t0
    for _ in range(steps):
        action = np.array([[rng.uniform(0.0, 1.0)], [rng.uniform(-1.0, 1.0)]])
        t0 = clock()
        env.step(action=action)
        done = robot.collision or env.done()
        t_step += clock() - t0
        if done:
            t0 = clock()
            env.reset()
            t_reset += clock() - t0
    return steps / t_step, steps / (t_step + t_reset)


def compare(steps: int, repeats: int, seed: int = 0) -> dict[str, dict[str, list[float]]]:
    """Steps/s per repeat of IR-SIM, the v0 and the v1 default, interleaved: for each,
    ``no_resets`` and ``with_resets`` lists."""
    out = {k: {"no_resets": [], "with_resets": []} for k in ("IR-SIM", "v0", "v1")}
    with tempfile.TemporaryDirectory() as tmp:
        irs = make_irsim(Path(tmp))
        run_irsim(irs, max(50, steps // 10), seed + 1000)  # warm-up
        for r in range(repeats):
            bare, with_resets = run_irsim(irs, steps, seed + r)
            out["IR-SIM"]["no_resets"].append(bare)
            out["IR-SIM"]["with_resets"].append(with_resets)
            for name, env_id in (("v0", DEFAULT_ID), ("v1", V1_ID)):
                m = measure(lambda e=env_id: gym.make(e), "follow", steps, 1, seed=seed + r)
                for k in ("no_resets", "with_resets"):
                    out[name][k] += m[k]
    return out


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2000, help="steps per repeat [steps]")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.repeats < 1:
        ap.error("--steps and --repeats must be >= 1")
    print(machine())
    figures = compare(a.steps, a.repeats)
    names = {"IR-SIM": "IR-SIM 2.12 diff + 16-beam lidar2d", "v0": DEFAULT_ID, "v1": V1_ID}
    print(f"\nsteps/s, median [min-max] of {a.repeats} repeats\n")
    print("| env | no resets | with resets | x IR-SIM (no resets) | x IR-SIM (with resets) |")
    print("|---|---:|---:|---:|---:|")
    ref = figures["IR-SIM"]
    for key, m in figures.items():
        x = {k: [v / i for v, i in zip(m[k], ref[k], strict=True)] for k in m}
        print(f"| {names[key]} | {fmt(m['no_resets'])} | {fmt(m['with_resets'])} | "
              f"{fmt(x['no_resets'], 2)} | {fmt(x['with_resets'], 2)} |")  # fmt: skip
    v1 = statistics.median(a / b for a, b in zip(figures["v1"]["with_resets"],
                                                 ref["with_resets"], strict=True))  # fmt: skip
    print(f"\nv1 / IR-SIM (with resets, per repeat, same load): {v1:.2f} (issue 18: >= 8)")


if __name__ == "__main__":
    main()

"""Physics cost per substep and per control step, for each vehicle.

Run::

    .venv/bin/python -m benchmarks.bench_physics [--repeats 7] [--steps 2000]

Prints, per vehicle: the Python wheel/motor/contact code of one substep
(``vehicle.apply_forces``), one full substep (that plus ``pymunk.Space.step`` in a box of four
walls), and one control step of 5 substeps (``world.step_control(5)``, wheel-speed loops
included), in microseconds: the median over repeats and the spread (min-max) across repeats.
The robot drives a weaving path so steering, motors and contact all work.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from mobrob_gym.world import VEHICLE_KINDS, Ground, World, make_vehicle

WALLS = np.array([[-20, -20, 20, -20], [20, -20, 20, 20], [20, 20, -20, 20], [-20, 20, -20, -20]])


def _world(kind: str) -> World:
    veh = make_vehicle(kind)
    world = World(WALLS, veh, ground=Ground(mu=0.8))
    veh.set_command(0.6, 0.5 * veh.spec.max_turn)
    for _ in range(20):  # get moving
        world.step_control(5)
    return world


def _time_apply(world: World, steps: int) -> float:
    veh = world.vehicle
    dt = world.config.dt
    mu = world.ground.mu
    t0 = time.perf_counter()
    for _ in range(steps):
        veh.apply_forces(dt, mu)
    return (time.perf_counter() - t0) / steps * 1e6


def _time_substep(world: World, steps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(steps):
        world.substep()
    return (time.perf_counter() - t0) / steps * 1e6


def _time_control(world: World, steps: int) -> float:
    veh = world.vehicle
    turn = veh.spec.max_turn
    t0 = time.perf_counter()
    for i in range(steps):
        veh.set_command(0.6, 0.5 * turn * math.sin(0.01 * i))
        world.step_control(5)
    return (time.perf_counter() - t0) / steps * 1e6


def _stats(samples: list[float]) -> str:
    return f"{statistics.median(samples):8.2f} ({min(samples):6.2f}-{max(samples):6.2f})"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--steps", type=int, default=2000, help="substeps / control steps")
    args = parser.parse_args(argv)
    cols = ("apply_forces [us]", "substep [us]", "control step x5 [us]")
    header = f"{'vehicle':16s} " + " ".join(f"{c:>24s}" for c in cols)
    print(header)
    print("-" * len(header))
    for kind in VEHICLE_KINDS:
        apply_s, sub_s, ctrl_s = [], [], []
        for _ in range(args.repeats):
            apply_s.append(_time_apply(_world(kind), args.steps))
            sub_s.append(_time_substep(_world(kind), args.steps))
            ctrl_s.append(_time_control(_world(kind), args.steps // 5))
        print(f"{kind:16s} {_stats(apply_s):>24s} {_stats(sub_s):>24s} {_stats(ctrl_s):>24s}")
    print(f"median (min-max) over {args.repeats} repeats; 1 control step = 5 substeps of 10 ms")


if __name__ == "__main__":
    main()

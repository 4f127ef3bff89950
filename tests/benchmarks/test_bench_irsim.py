"""benchmarks.bench_irsim: the IR-SIM reference world is the one its docstring describes, it
runs, and the comparison reports every env on the same repeats."""

from __future__ import annotations

import math

import numpy as np

from benchmarks.bench_irsim import compare, make_irsim, run_irsim


def test_reference_world_is_a_diff_drive_with_a_16_beam_lidar(tmp_path) -> None:
    env = make_irsim(tmp_path)
    assert env.robot.kinematics == "diff"
    scan = env.get_lidar_scan()
    assert len(scan["ranges"]) == 16
    assert math.isclose(scan["range_max"], 5.0)
    before = np.array(env.robot.state, dtype=float).ravel()
    bare, with_resets = run_irsim(env, 20, seed=0)
    assert bare >= with_resets > 0
    after = np.array(env.robot.state, dtype=float).ravel()
    assert not np.allclose(before, after)  # it drove
    ranges = np.asarray(env.get_lidar_scan()["ranges"], dtype=float)
    assert (ranges < 5.0).any()  # the room's walls are in range somewhere


def test_compare_measures_all_three_on_each_repeat() -> None:
    out = compare(steps=30, repeats=2)
    assert set(out) == {"IR-SIM", "v0", "v1"}
    for figures in out.values():
        assert len(figures["no_resets"]) == len(figures["with_resets"]) == 2
        assert all(v > 0 for v in figures["with_resets"])

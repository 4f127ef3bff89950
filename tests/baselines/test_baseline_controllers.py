"""The controllers' laws on synthetic observations (no env): they steer toward the path, slow
for bends, keep a stopped pure-pursuit target put, and keep per-row state per row."""

from __future__ import annotations

import math

import numpy as np
import pytest
from baseline_helpers import make_description, synthetic_obs

from baselines import CONTROLLER_NAMES, applies_to, make_controller
from baselines.actuation import Actuation
from mobrob_gym.world import VEHICLE_KINDS

PAIRS = [
    (name, kind)
    for name in CONTROLLER_NAMES
    for kind in VEHICLE_KINDS
    if applies_to(name, make_description(kind).vehicle)
]
LINE = np.array([[-5.0, 0.0], [10.0, 0.0]])


def _yaw_sign(action: np.ndarray, kind: str) -> float:
    """The sign of the yaw the action asks for (> 0: left)."""
    act = Actuation(make_description(kind).vehicle)
    return float(np.sign(action[1] * (act.steer_sign if act.steered else 1.0)))


def _circle(radius: float, n: int = 400) -> np.ndarray:
    ang = np.linspace(0.0, 2.0 * math.pi, n)
    return np.stack([radius * np.sin(ang), radius * (1.0 - np.cos(ang))], axis=1)


@pytest.mark.parametrize(("name", "kind"), PAIRS)
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_turns_toward_the_path(name: str, kind: str, side: float) -> None:
    """0.3 m beside the path: turn toward it while driving on. With the hand-set parameters:
    tuned ones may rotate a differential robot on the spot first (pure pursuit's look-ahead
    shorter than the offset asks for a radius near 0, which its regulated speed law stops
    for), which is also a way toward the path."""
    desc = make_description(kind)
    ctrl = make_controller(f"{name}:untuned", desc)
    obs = synthetic_obs(desc.layout, LINE, (0.0, side * 0.3, 0.0), speed=0.4)
    action, _ = ctrl.predict(obs)
    assert _yaw_sign(action, kind) == -side
    assert action[0] > 0.0


@pytest.mark.parametrize(("name", "kind"), PAIRS)
def test_on_the_path_drives_straight(name: str, kind: str) -> None:
    desc = make_description(kind)
    ctrl = make_controller(name, desc)
    obs = synthetic_obs(desc.layout, LINE, (0.0, 0.0, 0.0), speed=0.4)
    action, _ = ctrl.predict(obs)
    assert action[0] > 0.2
    assert abs(action[1]) < 1e-6


@pytest.mark.parametrize(
    ("name", "kind"), [p for p in PAIRS if p[0] not in ("steering", "stop_turn_go")]
)
def test_bend_turns_left_and_slows(name: str, kind: str) -> None:
    desc = make_description(kind)
    # a bend of 0.6 m radius, tighter than the radius below which the speed law slows
    kw = {"regulated_min_radius": 1.0}
    straight, _ = make_controller(name, desc, **kw).predict(
        synthetic_obs(desc.layout, LINE, (0.0, 0.0, 0.0), speed=0.4)
    )
    bend, _ = make_controller(name, desc, **kw).predict(
        synthetic_obs(desc.layout, _circle(0.6), (0.0, 0.0, 0.0), speed=0.4)
    )
    assert _yaw_sign(bend, kind) == 1.0
    assert bend[0] < straight[0]


def test_steering_behaviour_corrects_only_outside_the_corridor() -> None:
    desc = make_description("differential")
    ctrl = make_controller("steering", desc, radius=0.1, prediction_time=0.5)
    inside, _ = ctrl.predict(synthetic_obs(desc.layout, LINE, (0.0, 0.05, 0.0), speed=0.5))
    assert inside[1] == 0.0
    # heading 0.3 rad away: the position predicted 0.25 m ahead is 0.07 m further out
    outside, _ = ctrl.predict(synthetic_obs(desc.layout, LINE, (0.0, 0.05, 0.3), speed=0.5))
    assert outside[1] < 0.0


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_pure_pursuit_target_stays_put_when_stopped(kind: str) -> None:
    desc = make_description(kind)
    ctrl = make_controller(
        "pure_pursuit", desc, min_lookahead=0.3, max_lookahead=0.9, lookahead_time=1.2
    )
    # sparse waypoints: one segment 15 m long; the robot is stopped
    obs = synthetic_obs(desc.layout, LINE, (0.0, 0.1, 0.0), speed=0.0)
    fields = desc.layout.decode(obs[None])
    first = None
    for _ in range(50):
        lookahead, target = ctrl.lookahead_target(fields)
        action, _ = ctrl.predict(obs)
        first = action if first is None else first
        np.testing.assert_array_equal(action, first)
    np.testing.assert_allclose(lookahead, [0.3])
    np.testing.assert_allclose(target, [[0.3, -0.1]], atol=1e-6)
    # speed-scaled, clamped to the max
    fast = desc.layout.decode(synthetic_obs(desc.layout, LINE, (0.0, 0.1, 0.0), speed=1.4)[None])
    np.testing.assert_allclose(ctrl.lookahead_target(fast)[0], [0.9])


def test_batch_equals_rows_one_at_a_time() -> None:
    desc = make_description("differential")
    rng = np.random.default_rng(1)
    poses = [(0.0, y, th) for y, th in rng.uniform(-0.4, 0.4, (6, 2))]
    obs = np.stack([synthetic_obs(desc.layout, _circle(1.5), p, speed=0.3) for p in poses])
    for name in CONTROLLER_NAMES:
        batch = make_controller(name, desc)
        singles = [make_controller(name, desc) for _ in poses]
        for _ in range(3):
            a_batch, _ = batch.predict(obs)
            a_single = np.stack([c.predict(o)[0] for c, o in zip(singles, obs, strict=True)])
            np.testing.assert_allclose(a_batch, a_single, rtol=1e-5, atol=1e-6)


def test_stop_turn_go_stops_turns_then_goes_per_row() -> None:
    desc = make_description("differential")
    ctrl = make_controller("stop_turn_go", desc)
    moving_away = synthetic_obs(desc.layout, LINE, (0.0, 0.0, math.pi / 2), speed=0.3)
    aligned = synthetic_obs(desc.layout, LINE, (0.0, 0.0, 0.0), speed=0.0)
    stopped_away = synthetic_obs(desc.layout, LINE, (0.0, 0.0, math.pi / 2), speed=0.0)
    a, _ = ctrl.predict(np.stack([moving_away, aligned]))
    assert a[0, 0] == 0.0 and a[0, 1] == 0.0  # large error, still moving: stop
    assert a[1, 0] > 0.0  # aligned: drive
    a, _ = ctrl.predict(np.stack([stopped_away, aligned]))
    assert a[0, 0] == 0.0 and a[0, 1] < 0.0  # stopped: turn right on the spot, toward +x
    # row 0 is still turning; a new episode on row 1 only resets row 1
    a, _ = ctrl.predict(np.stack([stopped_away, aligned]), episode_start=np.array([False, True]))
    assert a[0, 0] == 0.0 and a[0, 1] < 0.0
    assert ctrl.phase.tolist() == [2, 0]
    # aim within tolerance: back to driving
    a, _ = ctrl.predict(np.stack([aligned, aligned]))
    assert (a[:, 0] > 0.0).all()


def test_regulated_speed_brakes_for_the_bend_ahead() -> None:
    from baselines.base import SpeedParams, regulated_speed
    from baselines.geometry import LocalPath

    p = SpeedParams(cruise_speed=0.6, min_speed=0.15, regulated_min_radius=0.9, decel=0.5)
    # straight for 0.25 m, then a 90 degree corner: sampled at 0.25 m, r = 0.25 / (pi/2) [m]
    pts = np.array([[[0.0, 0.0], [0.25, 0.0], [0.25, 0.25], [0.25, 0.5]]])
    path = LocalPath(pts)
    limit = max(0.6 * (0.25 / (np.pi / 2)) / 0.9, 0.15)
    v = regulated_speed(p, 1.0, path, remaining=np.array([10.0]))
    np.testing.assert_allclose(v, [np.sqrt(limit**2 + 2 * 0.5 * 0.25)])
    assert v[0] < 0.6
    xs = np.arange(0.0, 1.01, 0.25)
    straight = LocalPath(np.stack([xs, 0 * xs], 1)[None])
    np.testing.assert_allclose(regulated_speed(p, 1.0, straight, np.array([10.0])), [0.6])
    np.testing.assert_allclose(regulated_speed(p, 0.5, straight, np.array([10.0])), [0.5])
    # the approach to the end of the path
    np.testing.assert_allclose(regulated_speed(p, 1.0, straight, np.array([0.2])), [0.3])

"""Vehicles: dead reckoning vs truth, emergent slip, speed loop, parameters and spec."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.world import (
    VEHICLE_KINDS,
    AckermannParams,
    DifferentialParams,
    Ground,
    TricycleParams,
    World,
    make_vehicle,
)
from mobrob_gym.world.vehicle_base import GRAVITY

FAST = {"drive": {"max_wheel_accel": 1000.0}}  # no setpoint ramp: raw steps


def _world(kind, mu=1.0, params=None):
    veh = make_vehicle(kind, params)
    return veh, World(None, veh, ground=Ground(mu=mu))


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_dead_reckoning_follows_truth_on_high_friction(kind, drive):
    rows = drive(kind, mu=1.0, v=0.4, distance=10.0, turn_fraction=0.6)
    dist = rows[-1, 0]
    assert dist >= 10.0
    assert rows[:, 1].max() < 0.02 * dist, f"{kind}: max error {rows[:, 1].max():.3f} m"
    assert rows[-1, 2] < 0.02


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_slip_makes_odometry_diverge_and_grow(kind, drive):
    """Same aggressive manoeuvre (full turns at 1 m/s, hard acceleration) on a slippery and a
    grippy floor: only physics differs, no noise is added."""
    kwargs = dict(v=1.0, distance=15.0, turn_fraction=1.0, period=3.0, params={
        "drive": {"max_wheel_accel": 50.0}})  # fmt: skip
    slippery = drive(kind, mu=0.15, **kwargs)
    grippy = drive(kind, mu=1.0, **kwargs)
    assert slippery[-1, 1] > 0.05 * slippery[-1, 0]
    assert slippery[-1, 1] > 5.0 * grippy[-1, 1]
    err_at = lambda d: slippery[np.searchsorted(slippery[:, 0], d), 1]  # noqa: E731
    assert err_at(5.0) < err_at(10.0) < slippery[-1, 1]


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_wheel_spin_under_hard_acceleration(kind):
    for mu, spins in [(0.15, True), (1.0, False)]:
        params = FAST if spins else None  # ramped setpoints on the grippy floor
        veh, world = _world(kind, mu, params)
        veh.set_command(1.0, 0.0)
        excess = []
        for _ in range(10):
            world.step_control(5)
            excess.append(max(w.omega * w.radius for w in veh._driven) - veh.speed)
        if spins:
            assert max(excess) > 0.3, f"{kind}: no wheel spin ({max(excess):.3f} m/s)"
        else:
            assert max(excess) < 0.03, f"{kind}: spin on a grippy floor ({max(excess):.3f})"


@pytest.mark.parametrize("kind", ["differential", "ackermann"])
def test_wheels_lock_under_hard_braking(kind):
    veh, world = _world(kind, 0.15, FAST)
    veh.set_command(0.8, 0.0)
    for _ in range(60):
        world.step_control(5)
    assert veh.speed == pytest.approx(0.8, abs=0.02)
    veh.read_increments()
    p0 = veh.pose
    veh.set_command(0.0, 0.0)
    for _ in range(4):
        world.step_control(5)
    moved = float(np.hypot(*(veh.pose[:2] - p0[:2])))
    measured = float(np.mean(veh.read_increments()[:2]))
    assert veh.speed > 0.4  # still sliding
    assert all(abs(w.omega * w.radius) < 0.1 for w in veh._driven)  # wheels (nearly) locked
    assert measured < 0.3 * moved


def test_sideways_skid_in_fast_sharp_turn():
    for mu, skids in [(0.1, True), (1.0, False)]:
        veh, world = _world("differential", mu)
        veh.set_command(1.0, 0.0)
        for _ in range(40):
            world.step_control(5)
        veh.set_command(1.0, veh.spec.max_turn)
        lateral = []
        for _ in range(20):
            world.step_control(5)
            b = veh.body
            vx, vy = b.velocity_at_local_point((-veh.cog_x, 0.0))  # at the axle midpoint
            lateral.append(abs(-math.sin(b.angle) * vx + math.cos(b.angle) * vy))
        assert (max(lateral) > 0.2) is skids, f"mu={mu}: lateral {max(lateral):.3f} m/s"


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_wheel_speed_pid_settles_a_step(kind):
    veh, world = _world(kind, 1.0, FAST)
    veh.set_command(0.5, 0.0)
    target = 0.5 / veh.spec.wheel_radius
    t, hist = [], []
    for _ in range(400):  # 2 s of substeps, speed loop once per 5
        if len(hist) % 5 == 0:
            veh.control_update(0.05)
        veh.apply_forces(world.config.dt, 1.0)
        world.space.step(world.config.dt)
        t.append(world.config.dt * (len(hist) + 1))
        hist.append([w.omega for w in veh._driven])
    t = np.array(t)
    om = np.array(hist) / target
    late = t >= 0.5
    assert np.all(np.abs(om[late] - 1.0) < 0.02), f"max dev {np.abs(om[late] - 1).max():.4f}"
    last = t >= 1.0
    assert np.ptp(om[last], axis=0).max() < 0.01  # no sustained oscillation


@pytest.mark.parametrize(
    ("kind", "params", "name", "unit", "value"),
    [
        ("differential", {"mass": -1.0}, "mass", "kg", "-1.0"),
        ("differential", {"mass": 0.0}, "mass", "kg", "0.0"),
        ("differential", {"wheel_base": 0.0}, "wheel_base", "m", "0.0"),
        ("differential", {"drive": {"wheel_radius": -0.03}}, "wheel_radius", "m", "-0.03"),
        ("differential", {"cog_x": math.nan}, "cog_x", "m", "nan"),
        ("tricycle_front", {"axle_distance": -0.3}, "axle_distance", "m", "-0.3"),
        ("tricycle_rear", {"max_steer": math.nan}, "max_steer", "rad", "nan"),
        ("ackermann", {"wheel_base": 0.0}, "wheel_base", "m", "0.0"),
        ("ackermann", {"drive": {"motor": {"k_t": math.nan}}}, "motor.k_t", "N m/A", "nan"),
        ("ackermann", {"drive": {"wheel_mass": math.nan}}, "wheel_mass", "kg", "nan"),
    ],
)
def test_invalid_params_raise_with_name_unit_value(kind, params, name, unit, value):
    with pytest.raises(ValueError) as err:
        make_vehicle(kind, params)
    msg = str(err.value)
    assert name in msg and f"[{unit}]" in msg and value in msg, msg


def test_unknown_kind_and_key_suggest_the_fix():
    with pytest.raises(ValueError, match="did you mean 'ackermann'"):
        make_vehicle("akerman")
    with pytest.raises(ValueError, match="did you mean 'wheel_base'"):
        make_vehicle("differential", {"wheelbase": 0.3})
    with pytest.raises(ValueError, match="support polygon"):
        make_vehicle("differential", {"cog_x": -0.3})


def test_spec_and_params_types():
    assert isinstance(make_vehicle("differential").params, DifferentialParams)
    assert isinstance(make_vehicle("tricycle_rear").params, TricycleParams)
    assert isinstance(make_vehicle("ackermann").params, AckermannParams)
    for kind in VEHICLE_KINDS:
        s = make_vehicle(kind).spec
        assert s.kind == kind
        assert 0.3 <= s.footprint_length <= 0.5 and s.max_speed == pytest.approx(1.0)
        if kind == "differential":
            assert s.can_turn_in_place and s.min_turn_radius == 0.0 and s.max_steer_rate == 0.0
        else:
            assert not s.can_turn_in_place
            assert math.radians(30) <= s.max_turn <= math.radians(35)
            assert s.min_turn_radius == pytest.approx(s.wheel_base / math.tan(s.max_turn))
            assert s.max_steer_rate > 0


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_static_loads_balance_the_weight(kind):
    veh = make_vehicle(kind)
    loads = np.array([w.load for w in veh.wheels])
    assert np.all(loads > 0)
    assert loads.sum() == pytest.approx(veh.mass * GRAVITY)
    xs = np.array([w.rx for w in veh.wheels])
    assert loads @ xs == pytest.approx(0.0, abs=1e-9)  # no pitching moment about the CoG


def test_command_from_action_clips_and_set_command_clamps():
    veh = make_vehicle("tricycle_front")
    assert veh.command_from_action(np.array([2.0, -3.0])) == (1.0, -veh.spec.max_turn)
    assert veh.command_from_action([0.5, 0.5]) == (0.5, 0.5 * veh.spec.max_turn)
    veh.set_command(5.0, 9.0)
    assert veh.v_command == 1.0 and veh.steer_target == veh.spec.max_turn
    with pytest.raises(ValueError, match="finite"):
        veh.set_command(math.nan, 0.0)


@pytest.mark.parametrize("kind", ["tricycle_front", "tricycle_rear", "ackermann"])
def test_steering_servo_is_rate_limited_and_measured(kind):
    veh, world = _world(kind)
    rate = veh.spec.max_steer_rate
    veh.set_command(0.3, veh.spec.max_turn)
    world.step_control(5)
    assert veh.steering_angle == pytest.approx(rate * 0.05)
    inc = veh.read_increments()
    assert inc[-1] == pytest.approx(rate * 0.03)  # mean over the 5 substeps
    for _ in range(20):
        world.step_control(5)
        veh.read_increments()
    assert veh.steering_angle == veh.spec.max_turn
    world.step_control(5)
    assert veh.read_increments()[-1] == pytest.approx(veh.spec.max_turn, abs=1e-15)


def test_wheel_states_for_rendering():
    veh, world = _world("differential")
    veh.set_command(0.5, 1.0)
    for _ in range(20):
        world.step_control(5)
    ws = veh.wheel_states()
    assert ws.shape == (3, 3) and np.all(np.isfinite(ws))
    x, y, th = veh.pose
    left = np.array([x - math.sin(th) * 0.15, y + math.cos(th) * 0.15])
    np.testing.assert_allclose(ws[1, :2], left, atol=1e-12)
    assert ws[0, 2] == pytest.approx(th)
    # The caster trails its contact point's velocity.
    vx, vy = veh.body.velocity_at_local_point((veh.wheels[2].rx, 0.0))
    assert ws[2, 2] == pytest.approx(math.atan2(vy, vx))

"""world/contact.py: the compiled contact substep against the Python solver it replaced."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from mobrob_gym.world import VEHICLE_KINDS, CirclePatch, Ground, RectPatch, World, make_vehicle
from mobrob_gym.world.contact import COLUMNS, contact_substep


def _reference_substep(veh, dt, mu, ang, w, vx, vy):
    """The Python solver of vehicle_base (before the kernel), on the Wheel attributes; returns
    the world-frame force and the torque."""
    c, s = math.cos(ang), math.sin(ang)
    u = c * vx + s * vy
    v = c * vy - s * vx
    u0, v0, w0 = u, v, w
    inv_m, inv_i = veh._inv_mass, veh._inv_moment
    if mu.__class__ is not float:
        for wh, m in zip(veh.wheels, mu, strict=True):
            wh.lim = m * wh.load * dt
    for wh in veh._driven:
        lim = mu * wh.load * dt if mu.__class__ is float else wh.lim
        wh.lim = lim
        pl, pt = wh.pl, wh.pt
        if pl * pl + pt * pt > lim * lim:
            f = lim / math.sqrt(pl * pl + pt * pt)
            pl *= f
            pt *= f
            wh.pl, wh.pt = pl, pt
        cd, sd = wh.cos_a, wh.sin_a
        jx = pl * cd - pt * sd
        jy = pl * sd + pt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (wh.rx * jy - wh.ry * jx) * inv_i
        om = wh.omega
        wh.spin += om * dt
        duty, inertia = wh.duty, wh.inertia
        torque = (wh.v_supply * duty - wh.v_bemf * om) * wh.gain
        t_max = wh.torque_max
        if -t_max <= torque <= t_max:
            jp = inertia + dt * (wh.damping + wh.visc)
            om = (inertia * om + dt * wh.torque_per_duty * duty) / jp
        else:
            jp = inertia + dt * wh.visc
            om = (inertia * om + dt * (t_max if torque > 0.0 else -t_max)) / jp
        wh.jp = jp
        wh.omega = om - pl * wh.radius / jp
    for wh in veh._passive:
        lim = mu * wh.load * dt if mu.__class__ is float else wh.lim
        wh.lim = lim
        pt = wh.pt
        if pt > lim:
            pt = wh.pt = lim
        elif pt < -lim:
            pt = wh.pt = -lim
        jx, jy = -pt * wh.sin_a, pt * wh.cos_a
        u += jx * inv_m
        v += jy * inv_m
        w += (wh.rx * jy - wh.ry * jx) * inv_i
    for wh in veh._driven:
        rx, ry, cd, sd = wh.rx, wh.ry, wh.cos_a, wh.sin_a
        pu, pv = u - w * ry, v + w * rx
        pt_old = wh.pt
        pt = pt_old - (pv * cd - pu * sd) * wh.m_lat
        r, jp, pl_old = wh.radius, wh.jp, wh.pl
        slip = pu * cd + pv * sd - wh.omega * r
        pl = pl_old - slip / (wh.k_long + r * r / jp)
        lim = wh.lim
        mag2 = pl * pl + pt * pt
        if mag2 > lim * lim:
            f = lim / math.sqrt(mag2)
            pl *= f
            pt *= f
        dl, dtt = pl - pl_old, pt - pt_old
        jx = dl * cd - dtt * sd
        jy = dl * sd + dtt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (rx * jy - ry * jx) * inv_i
        wh.omega -= dl * r / jp
        wh.pl, wh.pt = pl, pt
    for wh in veh._passive:
        rx, ry, cd, sd = wh.rx, wh.ry, wh.cos_a, wh.sin_a
        pt_old = wh.pt
        pt = pt_old - ((v + w * rx) * cd - (u - w * ry) * sd) * wh.m_lat
        lim = wh.lim
        pt = min(max(pt, -lim), lim)
        dtt = pt - pt_old
        jx, jy = -dtt * sd, dtt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (rx * jy - ry * jx) * inv_i
        wh.pt = pt
    m_dt = veh.mass / dt
    fx, fy = (u - u0) * m_dt, (v - v0) * m_dt
    return c * fx - s * fy, s * fx + c * fy, (w - w0) / (inv_i * dt)


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
@pytest.mark.parametrize("per_wheel_mu", [False, True])
def test_the_kernel_is_the_python_solver_bit_for_bit(kind, per_wheel_mu) -> None:
    veh = make_vehicle(kind)
    world = World(None, veh, ground=Ground(mu=0.3))  # slippery: the friction circle binds
    rng = np.random.default_rng(0)
    dt = world.config.dt
    n_driven, n_passive = len(veh._driven), len(veh._passive)
    for step in range(40):  # real states: drive hard, steer, brake
        veh.set_command(1.5 * math.cos(0.2 * step), veh.spec.max_turn * math.sin(0.3 * step))
        world.step_control(5)
        mu = list(rng.uniform(0.1, 1.0, len(veh.wheels))) if per_wheel_mu else 0.3
        clone = pickle.loads(pickle.dumps(veh))
        body = veh.body
        args = (body.angle, body.angular_velocity, body.velocity.x, body.velocity.y)
        want = _reference_substep(clone, dt, mu, *args)
        mu_rows = np.zeros(0)
        if per_wheel_mu:
            mu_rows = np.empty(len(mu))
            mu_rows[veh._wheel_rows] = mu
        got = contact_substep(
            veh._wheel_state,
            n_driven,
            n_passive,
            dt,
            0.0 if per_wheel_mu else mu,
            mu_rows,
            *args,
            veh._inv_mass,
            veh._inv_moment,
            veh.mass,
        )
        assert got == want
        rows = slice(0, n_driven + n_passive)
        np.testing.assert_array_equal(veh._wheel_state[rows], clone._wheel_state[rows])


def test_wheels_read_and_write_their_row_of_the_vehicle_table() -> None:
    veh = make_vehicle("ackermann")
    for wheel in veh.wheels:
        assert wheel._s is veh._wheel_state
        row = veh._wheel_state[wheel._i]
        for j, name in enumerate(COLUMNS):
            assert getattr(wheel, name) == row[j]
            assert type(getattr(wheel, name)) is float
    wheel = veh.wheels[0]
    wheel.omega = 3.5
    assert veh._wheel_state[wheel._i, COLUMNS.index("omega")] == 3.5
    clone = pickle.loads(pickle.dumps(veh))  # the table is shared after a round trip too
    assert all(w._s is clone._wheel_state for w in clone.wheels)
    assert clone.wheels[0].omega == 3.5


def test_per_wheel_friction_needs_one_value_per_wheel() -> None:
    veh = make_vehicle("differential")
    World(None, veh)
    with pytest.raises(ValueError, match="one per wheel"):
        veh.apply_forces(0.02, [0.5])


def test_the_column_indexes_follow_the_column_names() -> None:
    from mobrob_gym.world import contact

    for j, name in enumerate(contact.COLUMNS):
        assert getattr(contact, name.upper()) == j


def test_apply_forces_maps_per_wheel_friction_to_the_table_rows() -> None:
    """A vehicle whose wheels are listed caster, driven, passive, driven (table rows: driven,
    driven, passive, caster): ``apply_forces`` with one friction per wheel, end to end, equals
    the Python solver on the same wheel objects; a numpy scalar is one friction for all."""
    from mobrob_gym.world.vehicle_base import Vehicle
    from mobrob_gym.world.vehicles import DifferentialParams
    from mobrob_gym.world.wheels import Wheel

    p = DifferentialParams()
    d, half = p.drive, 0.5 * p.wheel_base
    base = make_vehicle("differential")
    wheels = [Wheel("caster", "caster", p.caster_x, 0.0, d), Wheel("left", "driven", 0.0, half, d),
              Wheel("skid", "passive", 0.5 * p.caster_x, 0.0, d),
              Wheel("right", "driven", 0.0, -half, d)]  # fmt: skip
    veh = Vehicle(base.spec, p, wheels, base.odometry, p.mass, p.cog_x, d)
    assert veh._wheel_rows.tolist() == [3, 0, 2, 1]
    rng = np.random.default_rng(5)
    for _ in range(20):
        for w in veh._driven:
            w.omega, w.duty = rng.uniform(-20, 20), rng.uniform(-1, 1)
        for w in veh._driven + veh._passive:
            w.pl, w.pt = rng.normal(0.0, 0.01, 2)
        veh.body.velocity = tuple(rng.normal(0.0, 0.5, 2))
        veh.body.angular_velocity = float(rng.normal(0.0, 1.0))
        veh.body.angle = float(rng.uniform(-3, 3))
        mu = [float(v) for v in rng.uniform(0.05, 1.0, 4)]
        clone = pickle.loads(pickle.dumps(veh))
        body = clone.body
        want = _reference_substep(clone, 0.02, mu, body.angle, body.angular_velocity,
                                  body.velocity.x, body.velocity.y)  # fmt: skip
        veh.apply_forces(0.02, mu)
        assert (veh.body.force.x, veh.body.force.y, veh.body.torque) == want
        rows = slice(0, 3)
        np.testing.assert_array_equal(veh._wheel_state[rows], clone._wheel_state[rows])
    veh.apply_forces(0.02, np.float64(0.4))  # a numpy scalar: one friction for every wheel
    assert veh.wheels[1].lim == pytest.approx(0.4 * veh.wheels[1].load * 0.02)


@pytest.mark.parametrize("kind", ["differential", "tricycle_front", "tricycle_rear", "ackermann"])
@pytest.mark.parametrize("patched", [False, True])
def test_run_substeps_is_apply_forces_at_the_floor_then_pymunk(kind, patched) -> None:
    """``Vehicle.run_substeps`` (one compiled call a substep) gives the body, the wheel table
    and the steering of the two calls it replaces, ``apply_forces(dt, ground.mu_under(...))``
    (or the one friction without patches) then ``space.step(dt)``, bit for bit, over control
    steps that drive the wheels across patches of several frictions."""
    patches = (CirclePatch(0.6, 0.0, 0.3, 0.2), RectPatch(1.0, -0.5, 1.6, 0.5, 0.05),
               CirclePatch(2.0, 0.2, 0.5, 0.4)) if patched else ()  # fmt: skip
    ground = Ground(0.8, patches)
    worlds = [World(None, make_vehicle(kind), ground=ground) for _ in range(2)]
    dt = worlds[0].config.dt
    rng = np.random.default_rng(3)
    seen = set()  # the frictions the wheels stood on
    for step in range(60):
        a = (float(rng.uniform(0.3, 1.0)), float(rng.uniform(-1.0, 1.0)))
        for w in worlds:
            w.vehicle.apply_action(*a)
            w.vehicle.control_update(5 * dt)
        new, old = worlds
        new.vehicle.run_substeps(new.space, ground, 5, dt)
        veh, body = old.vehicle, old.vehicle.body
        offsets = np.array([(w.rx, w.ry) for w in veh.wheels])
        for _ in range(5):
            pos = body.position
            mu = ground.mu_under(pos.x, pos.y, body.angle, offsets) if patched else 0.8
            seen.update(np.atleast_1d(mu).tolist())
            veh.apply_forces(dt, mu)
            old.space.step(dt)
        for attr in ("position", "velocity", "angle", "angular_velocity"):
            assert getattr(new.vehicle.body, attr) == getattr(old.vehicle.body, attr), (step, attr)
        np.testing.assert_array_equal(new.vehicle._wheel_state, old.vehicle._wheel_state)
        assert new.vehicle.steering_angle == old.vehicle.steering_angle
        assert new.vehicle._elapsed == old.vehicle._elapsed
    assert len(seen) >= (3 if patched else 1)  # the wheels crossed two patches at least

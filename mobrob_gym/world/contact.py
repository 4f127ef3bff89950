"""The wheel-floor contact of one physics substep, compiled: motors, warm start, one pass.

The model is :mod:`mobrob_gym.world.vehicle_base`'s (its module docstring: motors with
implicit back-EMF and viscous drag, sequential impulses with warm starting, the friction
circle per wheel); :func:`contact_substep` is its arithmetic in the order the Python version
had it (``tests/world/test_contact.py`` keeps that version as the reference and compares bit
for bit). It runs on the vehicle's wheel-state table (:data:`N_STATE` columns per wheel,
the rows of the driven wheels first, then the passive ones; see
:class:`~mobrob_gym.world.wheels.Wheel`), which it updates in place.

Why compiled: the substep runs five times per control step and does a few dozen small
operations on every wheel's attributes; one compiled call on the table does them without the
interpreter's overhead per operation (the timings are in BENCHMARKS.md).
"""

from __future__ import annotations

import math

from mobrob_gym.jit import kernel
from mobrob_gym.world.ground import mu_under_points

__all__ = ["COLUMNS", "N_STATE", "contact_on_floor", "contact_substep"]

# The wheel-state table's columns: contact impulses, spin, the substep's effective spin
# inertia and impulse limit, the motor duty; the steering-dependent geometry; the constants.
COLUMNS = (
    "pl", "pt", "omega", "spin", "jp", "lim", "duty",
    "cos_a", "sin_a", "k_long", "m_lat",
    "rx", "ry", "load", "radius",
    "inertia", "gain", "v_bemf", "damping", "visc", "v_supply", "torque_per_duty", "torque_max",
)  # fmt: skip
N_STATE = len(COLUMNS)
PL, PT, OMEGA, SPIN, JP, LIM, DUTY = range(7)  # the column indexes, in COLUMNS' order
COS_A, SIN_A, K_LONG, M_LAT = range(7, 11)
RX, RY, LOAD, RADIUS = range(11, 15)
INERTIA, GAIN, V_BEMF, DAMPING, VISC, V_SUPPLY, TORQUE_PER_DUTY, TORQUE_MAX = range(15, N_STATE)


@kernel
def contact_substep(
    st, n_driven, n_passive, dt, mu, mu_rows, ang, w, vx, vy, inv_m, inv_i, mass
):  # pragma: no cover - compiled
    """One substep of ``dt`` [s] on the wheel-state table ``st`` (rows: ``n_driven`` driven
    wheels, then ``n_passive`` passive ones); the floor friction is ``mu`` [-] for every wheel
    or, when ``mu_rows`` has an entry per row, ``mu_rows[i]``. The body: heading ``ang``
    [rad], yaw rate ``w`` [rad/s], world velocity ``vx``, ``vy`` [m/s] of the centre of
    gravity, ``inv_m`` [1/kg], ``inv_i`` [1/(kg m^2)], ``mass`` [kg].

    Returns the world-frame force ``(fx, fy)`` [N] and the torque [N m] that make pymunk's
    step produce the velocity change the impulses predict."""
    per_row = mu_rows.shape[0] > 0
    c = math.cos(ang)
    s = math.sin(ang)
    u = c * vx + s * vy  # CoG velocity in the body frame
    v = c * vy - s * vx
    u0 = u
    v0 = v
    w0 = w
    # 1) Motors and warm start (last substep's impulses) of the driven wheels ...
    for i in range(n_driven):
        lim = (mu_rows[i] if per_row else mu) * st[i, LOAD] * dt
        st[i, LIM] = lim
        pl = st[i, PL]
        pt = st[i, PT]
        if pl * pl + pt * pt > lim * lim:
            f = lim / math.sqrt(pl * pl + pt * pt)
            pl *= f
            pt *= f
            st[i, PL] = pl
            st[i, PT] = pt
        cd = st[i, COS_A]
        sd = st[i, SIN_A]
        jx = pl * cd - pt * sd
        jy = pl * sd + pt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (st[i, RX] * jy - st[i, RY] * jx) * inv_i
        om = st[i, OMEGA]
        # pymunk moves bodies with the velocity from before this step's forces; the spin
        # angle does the same, so encoders and body stay consistent.
        st[i, SPIN] += om * dt
        duty = st[i, DUTY]
        inertia = st[i, INERTIA]
        # Motor torque G k_t i at the wheel; the current limit gives a constant torque.
        torque = (st[i, V_SUPPLY] * duty - st[i, V_BEMF] * om) * st[i, GAIN]
        t_max = st[i, TORQUE_MAX]
        if -t_max <= torque <= t_max:
            jp = inertia + dt * (st[i, DAMPING] + st[i, VISC])
            om = (inertia * om + dt * st[i, TORQUE_PER_DUTY] * duty) / jp
        else:
            jp = inertia + dt * st[i, VISC]
            om = (inertia * om + dt * (t_max if torque > 0.0 else -t_max)) / jp
        st[i, JP] = jp  # effective spin inertia this substep (implicit damping)
        st[i, OMEGA] = om - pl * st[i, RADIUS] / jp
    # ... and of the passive wheels (lateral impulse only).
    for i in range(n_driven, n_driven + n_passive):
        lim = (mu_rows[i] if per_row else mu) * st[i, LOAD] * dt
        st[i, LIM] = lim
        pt = st[i, PT]
        if pt > lim:
            pt = lim
            st[i, PT] = pt
        elif pt < -lim:
            pt = -lim
            st[i, PT] = pt
        jx = -pt * st[i, SIN_A]
        jy = pt * st[i, COS_A]
        u += jx * inv_m
        v += jy * inv_m
        w += (st[i, RX] * jy - st[i, RY] * jx) * inv_i
    # 2) One corrective pass (sequential impulses), friction circle per wheel.
    for i in range(n_driven):
        rx = st[i, RX]
        ry = st[i, RY]
        cd = st[i, COS_A]
        sd = st[i, SIN_A]
        pu = u - w * ry
        pv = v + w * rx
        pt_old = st[i, PT]
        pt = pt_old - (pv * cd - pu * sd) * st[i, M_LAT]
        r = st[i, RADIUS]
        jp = st[i, JP]
        pl_old = st[i, PL]
        slip = pu * cd + pv * sd - st[i, OMEGA] * r
        pl = pl_old - slip / (st[i, K_LONG] + r * r / jp)
        lim = st[i, LIM]
        mag2 = pl * pl + pt * pt
        if mag2 > lim * lim:
            f = lim / math.sqrt(mag2)
            pl *= f
            pt *= f
        dl = pl - pl_old
        dtt = pt - pt_old
        jx = dl * cd - dtt * sd
        jy = dl * sd + dtt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (rx * jy - ry * jx) * inv_i
        st[i, OMEGA] -= dl * r / jp
        st[i, PL] = pl
        st[i, PT] = pt
    for i in range(n_driven, n_driven + n_passive):
        rx = st[i, RX]
        ry = st[i, RY]
        cd = st[i, COS_A]
        sd = st[i, SIN_A]
        pt_old = st[i, PT]
        pt = pt_old - ((v + w * rx) * cd - (u - w * ry) * sd) * st[i, M_LAT]
        lim = st[i, LIM]
        if pt > lim:
            pt = lim
        elif pt < -lim:
            pt = -lim
        dtt = pt - pt_old
        jx = -dtt * sd
        jy = dtt * cd
        u += jx * inv_m
        v += jy * inv_m
        w += (rx * jy - ry * jx) * inv_i
        st[i, PT] = pt
    # 3) The predicted velocity change as one force and one torque.
    m_dt = mass / dt
    fx = (u - u0) * m_dt
    fy = (v - v0) * m_dt
    return c * fx - s * fy, s * fx + c * fy, (w - w0) / (inv_i * dt)


@kernel
def contact_on_floor(
    st, n_driven, n_passive, dt, table, base, mu_rows, x0, y0, ang, w, vx, vy, inv_m, inv_i, mass
):  # pragma: no cover - compiled
    """:func:`contact_substep` at the floor friction under each wheel: ``mu_rows`` (one entry
    per row of ``st``) gets the friction under each row's contact point ``(RX, RY)`` of the
    body at ``(x0, y0)`` [m] (its origin, the centre of gravity), heading ``ang`` [rad], from
    the patch ``table`` over the base friction ``base``
    (:func:`~mobrob_gym.world.ground.mu_under_points`, what ``Ground.mu_under`` runs); then the
    substep with them. One call for what ``Vehicle.apply_forces(dt, ground.mu_under(...))``
    does in two: the same floats (without patches every row gets ``base``, which is what one
    friction for every wheel gives)."""
    mu_under_points(table, base, x0, y0, ang, st[:, RX : RY + 1], mu_rows)
    return contact_substep(
        st, n_driven, n_passive, dt, 0.0, mu_rows, ang, w, vx, vy, inv_m, inv_i, mass
    )

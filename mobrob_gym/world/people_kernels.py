"""Compiled step of the walkers beside the path (:class:`mobrob_gym.world.people.People`).

:func:`beside_step` is the loop that :meth:`People._step_beside_numpy` writes with numpy (its
reference in ``tests/world/test_people.py``): for a handful of people the numpy version is all
call overhead (about 0.5 ms per control step), the loop a few microseconds.

:func:`free_runs` counts, for the lane profiles that :class:`People` makes at reset, how many
lane offsets are free in a row from the centre line out (the numpy free tests and ``cumprod``
it replaced are the reference in ``tests/world/test_people_lanes.py``).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel
from mobrob_gym.world.map_index import _free_at

__all__ = ["beside_step", "free_runs", "walk_step"]


@kernel
def free_runs(p, nrm, offsets, side, n_max, free, clearance, out):  # pragma: no cover
    """``out[g]``: how many of the points ``p[g] + (side * offsets[j]) * nrm[g]``, ``j = 0,
    1, ...`` (at most ``n_max``) are free in a row from ``j = 0`` (``map_index._free_at`` at
    ``clearance`` [m] through an ``IndexedFreeTest``'s ``tables``, ``free``): the lane
    profiles' ``cumprod`` of the free tests summed over the first ``n_max`` offsets, the
    same floats, each row's tests stopping at its first point that is not free."""
    bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb, grid = free
    for g in range(p.shape[0]):
        count = 0
        for j in range(n_max):
            o = side * offsets[j]
            x = p[g, 0] + o * nrm[g, 0]
            y = p[g, 1] + o * nrm[g, 1]
            if not _free_at(x, y, bounds, edges, slope, b_start, b_items, b_y0, b_inv, nb,
                            grid, clearance):  # fmt: skip
                break
            count += 1
        out[g] = count


@inline_kernel
def _sign(v):  # pragma: no cover - compiled
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return 0.0


@inline_kernel
def _beside_one(i, period, u, far, s, o, direction, side, crossing, dwell, speed, positions,
                profile, prof_ds, cum, pts, nrm, seg_len, length, closed, ca, sa, dwell_prob,
                dwell_max, p_cross):  # pragma: no cover - compiled  # fmt: skip
    """Advance beside-walker ``i`` by ``period`` [s] (see :func:`beside_step`)."""
    n_seg = seg_len.shape[0]
    n_grid = profile.shape[2]
    cr = crossing[i]
    sp = speed[i]
    si = s[i] + (ca if cr else 1.0) * sp * period * direction[i]
    if closed:
        si = np.mod(si, length)
    else:
        if si < 0.0:
            si = -si
            direction[i] = -direction[i]
        elif si > length:
            si = 2.0 * length - si
            direction[i] = -direction[i]
        si = min(max(si, 0.0), length)
    sd = -side[i] if cr else side[i]
    sm = np.mod(si, length) if closed else si
    k = int(np.rint(sm / prof_ds))
    k = min(max(k, 0), n_grid - 1)
    target = sd * profile[i, 1 if sd > 0.0 else 0, k]
    step = (sa if cr else 1.0) * sp * period
    oo = o[i]
    on = oo + min(max(target - oo, -step), step)
    if cr and _sign(on) != _sign(oo) and u[i, 1] < dwell_prob and far:
        dwell[i] = u[i, 2] * dwell_max
    arrived = cr and abs(on - target) <= 1e-9
    if arrived:
        side[i] = sd
    crossing[i] = (cr and not arrived) or ((not cr) and u[i, 0] < p_cross and far)
    s[i] = si
    o[i] = on
    # the point at (si, on): the centre line and its interpolated normal
    j = np.searchsorted(cum, sm, side="right") - 1
    j = min(max(j, 0), n_seg - 1)
    f = min(max((sm - cum[j]) / seg_len[j], 0.0), 1.0)
    px = pts[j, 0] + f * (pts[j + 1, 0] - pts[j, 0])
    py = pts[j, 1] + f * (pts[j + 1, 1] - pts[j, 1])
    nx = (1.0 - f) * nrm[j, 0] + f * nrm[j + 1, 0]
    ny = (1.0 - f) * nrm[j, 1] + f * nrm[j + 1, 1]
    h = max(math.hypot(nx, ny), 1e-12)
    positions[i, 0] = px + on * (nx / h)
    positions[i, 1] = py + on * (ny / h)


@kernel
def beside_step(idx, period, u, far, s, o, direction, side, crossing, dwell, speed, positions,
                profile, prof_ds, cum, pts, nrm, seg_len, length, closed, ca, sa, dwell_prob,
                dwell_max, p_cross):  # pragma: no cover - compiled  # fmt: skip
    """Advance the beside-walkers ``idx`` by ``period`` [s] (state arrays updated in place;
    see :meth:`mobrob_gym.world.people.People._step_beside_numpy` for the rules); ``far``
    ``(N,)`` bool: the robot is beyond the yield distance."""
    for q in range(idx.shape[0]):
        i = idx[q]
        _beside_one(i, period, u, far[i], s, o, direction, side, crossing, dwell, speed,
                    positions, profile, prof_ds, cum, pts, nrm, seg_len, length, closed, ca, sa,
                    dwell_prob, dwell_max, p_cross)  # fmt: skip


@kernel
def walk_step(period, robot_x, robot_y, yield_distance, keep_clear, u, modes, s, o, direction,
              side, crossing, dwell, speed, positions, old, velocities, goal, arrived, profile,
              prof_ds, cum, pts, nrm, seg_len, length, closed, ca, sa, dwell_prob, dwell_max,
              p_cross):  # pragma: no cover - compiled  # fmt: skip
    """One step of everyone (see :meth:`mobrob_gym.world.people.People.step`): a pausing
    person waits out ``period`` [s]; beside-walkers as :func:`beside_step`; wanderers walk
    ``speed * period`` towards their goal (``arrived[i]`` (int8) 1 on reaching it: the caller
    picks the next). A step that would end closer than ``keep_clear`` [m] to the robot and
    closer than before is not taken: the person stands this step, and a beside-walker turns
    round (``direction`` flipped) and gives up a crossing (``crossing`` False: back to its
    side), a wanderer gets ``arrived`` 2 (the caller sends it to another waypoint after a
    short pause), so that a robot waiting for the person is not waited for in turn;
    ``keep_clear`` 0 never blocks. ``old`` gets
    the positions before, ``velocities`` the step's. Returns how many have ``arrived`` set."""
    n_arrived = 0
    for i in range(modes.shape[0]):
        ox = positions[i, 0]
        oy = positions[i, 1]
        old[i, 0] = ox
        old[i, 1] = oy
        s0 = s[i]
        o0 = o[i]
        d0 = direction[i]
        arrived[i] = 0
        waiting = dwell[i] > 0.0
        dwell[i] = max(dwell[i] - period, 0.0)
        if not waiting:
            if modes[i] == 0:
                far = math.hypot(ox - robot_x, oy - robot_y) > yield_distance
                _beside_one(i, period, u, far, s, o, direction, side, crossing, dwell, speed,
                            positions, profile, prof_ds, cum, pts, nrm, seg_len, length,
                            closed, ca, sa, dwell_prob, dwell_max, p_cross)  # fmt: skip
            else:
                vx = goal[i, 0] - ox
                vy = goal[i, 1] - oy
                dist = math.hypot(vx, vy)
                step = speed[i] * period
                if dist <= step:
                    positions[i, 0] = goal[i, 0]
                    positions[i, 1] = goal[i, 1]
                    arrived[i] = 1
                else:
                    frac = step / max(dist, 1e-12)
                    positions[i, 0] = ox + frac * vx
                    positions[i, 1] = oy + frac * vy
            if keep_clear > 0.0:
                d_new = math.hypot(positions[i, 0] - robot_x, positions[i, 1] - robot_y)
                if d_new < keep_clear and d_new < math.hypot(ox - robot_x, oy - robot_y):
                    positions[i, 0] = ox
                    positions[i, 1] = oy
                    s[i] = s0
                    o[i] = o0
                    if modes[i] == 0:  # turns round and gives up a crossing
                        direction[i] = -d0
                        crossing[i] = False
                    else:  # steps aside: another waypoint after a short pause
                        arrived[i] = 2
        velocities[i, 0] = (positions[i, 0] - ox) / period
        velocities[i, 1] = (positions[i, 1] - oy) / period
        if arrived[i] != 0:
            n_arrived += 1
    return n_arrived

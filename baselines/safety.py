"""The followers' safety stop: slow down and stop while the scan shows something close ahead.

Every path follower ends its step here (:meth:`baselines.base.Controller.predict`), as a real
follower's command passes a collision monitor before it reaches the motors (Nav2's Regulated
Pure Pursuit checks for a collision along its commanded arc; Nav2's Collision Monitor slows or
stops the robot while scan points lie in a zone ahead of it). It reads only the observation's
``scan`` field (decoded by name through the layout, the beam angles from
``layout.beam_angles``), so without a scan field (the v0 layouts) it does nothing and the
action is the follower's own, bit for bit.

Each step, per row:

1. The beam ends with a return (``range < max_range``: a dropped beam, or one past the
   scanner's reach, reads ``max_range`` and shows nothing) are points in the robot frame; the
   scanner sits at the robot's reference point. With ``hold_dropped`` (the default) a beam
   without a return in the newest scan keeps the return it had in the scan before: a missing
   return is no evidence that the space is free, as in ROS costmap_2d's obstacle layer, whose
   ``inf_is_valid`` (false by default) drops readings without a return instead of clearing
   with them. A 16-beam ring sees a person a metre away on one or two beams, at grazing
   incidence on the disc's side, where dropouts are most frequent (the realistic scanner drops
   up to 31 % there); without the hold, one dropout made the person vanish and released a robot
   that had stopped for them. Only one scan back is held (0.18 s at 5.5 Hz), so a beam that
   keeps reading nothing clears at the next scan. This is the stop's only per-row state:
   :meth:`SafetyStop.reset_rows` forgets it at an episode start, and a new batch size resets
   every row.
2. The commanded motion is an arc: speed ``v`` [m/s] and curvature ``kappa`` [1/m] decoded
   from the action (``omega / v`` for differential drive, ``tan(delta) / L`` for the steered
   vehicles). Driving backwards, the arc and the footprint are mirrored: the zone lies behind
   the robot, so reversing is no way around the stop.
3. A point is in the way when its distance from the arc is at most the footprint's half-width
   plus ``margin`` and it lies ahead of the reference point along the arc; its *gap* is its arc
   length past the footprint's front edge (rear edge when reversing), at least 0.
4. The ``min_points``-th smallest gap ``g`` sets the speed scale::

       slow = max(slow_distance, stop_distance + |v| * time_to_collision)
       scale = clip((g - stop_distance) / (slow - stop_distance), 0, 1)

   so the robot brakes linearly from full speed at ``slow`` to a standstill at
   ``stop_distance``, and at speed it starts braking ``time_to_collision`` seconds before it
   would reach the stop line. The speed command is multiplied by ``scale``; a scaled speed
   below ``creep_speed`` becomes 0, so the robot stands still in finite time a little before
   the stop line instead of creeping up to it (the linear ramp alone approaches it
   exponentially). The turn command
   is kept: a robot may still turn on the spot away from a person, and a steered vehicle keeps
   its wheel angle). When the thing in the way leaves, the scale is 1 again.

The v1 observation holds the last scan between scans; a held scan is up to one scan period
old (0.18 s at 5.5 Hz), so the robot may be up to ``|v| / scan_rate`` closer than it shows.
``stop_distance`` covers that at the followers' cruise speeds.

Defaults and their sources:

- ``time_to_collision`` 1.0 s: Nav2 Regulated Pure Pursuit's
  ``max_allowed_time_to_collision_up_to_carrot`` default (``use_collision_detection`` is on
  by default there too).
- ``stop_distance`` 0.2 m, ``slow_distance`` 0.4 m, ``margin`` 0.2 m: after the Nav2 Collision
  Monitor's example configuration (``collision_monitor_params.yaml``): a stop box reaching
  0.3 m ahead of ``base_footprint`` with a half-width of 0.3 m, and a slowdown box 0.1 m
  larger on each side, for a robot of about 0.1-0.2 m radius: about 0.2 m clear ahead of the
  body to stop, and 0.1-0.2 m to the side. ``margin`` takes the upper end (0.1 m until
  2026-12-18): on the v1 validation tracks, each tuned follower on every vehicle, 480
  episodes (``benchmarks/bench_safety.py``), 0.1 m let 6 episodes touch a person (every one
  a wanderer at the robot's front corner, which the zone's straight sides miss on a curve),
  0.2 m none, at 5 episodes that waited beside something in the wider zone until the time
  limit (``docs/baselines_results.md``, "People and the safety stop").
- ``creep_speed`` 0.05 m/s: Nav2 Regulated Pure Pursuit's ``min_approach_linear_velocity``
  default, the slowest speed it drives on the approach to the goal.
- ``min_points`` 1: the Collision Monitor asks for 4 points in a zone, for scanners of
  hundreds of beams; a 16-beam ring puts one or two beams on a person 1 m away, so one return
  is enough here (a spurious short reading then brakes the robot for one scan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobrob_gym.config import check_int, check_nonneg, check_positive

__all__ = ["SafetyStop", "SafetyStopParams"]


@dataclass(frozen=True)
class SafetyStopParams:
    """The safety stop of every follower (see the module docstring)."""

    enabled: bool = True  # act on the scan when the observation has one
    stop_distance: float = 0.2  # gap ahead of the footprint at which the speed is 0 [m]
    slow_distance: float = 0.4  # gap below which the speed scales down (at least) [m]
    time_to_collision: float = 1.0  # braking starts this long before the stop line [s]
    margin: float = 0.2  # added to the footprint's half-width: the zone's half-width [m]
    min_points: int = 1  # returns needed in the zone to act (the k-th nearest counts) [-]
    creep_speed: float = 0.05  # a scaled-down speed below this becomes 0 [m/s]
    hold_dropped: bool = True  # a beam without a return keeps its previous scan's return [-]

    def __post_init__(self) -> None:
        for key in ("enabled", "hold_dropped"):
            if not isinstance(getattr(self, key), bool | np.bool_):
                raise ValueError(f"{key} must be true or false, got {getattr(self, key)!r}")
        check_nonneg("stop_distance", self.stop_distance, "m")
        check_positive("slow_distance", self.slow_distance, "m")
        if not self.slow_distance > self.stop_distance:
            raise ValueError(
                f"slow_distance must be > stop_distance [m], got "
                f"{self.slow_distance!r} <= {self.stop_distance!r}; raise slow_distance"
            )
        check_nonneg("time_to_collision", self.time_to_collision, "s")
        check_nonneg("margin", self.margin, "m")
        check_int("min_points", self.min_points, 1)
        check_nonneg("creep_speed", self.creep_speed, "m/s")


class SafetyStop:
    """The safety stop of one controller: the params, its vehicle and its layout.

    Args:
        params: the :class:`SafetyStopParams`.
        vehicle: the env's ``VehicleSpec`` (footprint, ``wheel_base``, ``max_speed``,
            ``max_turn``).
        layout: the env's ``ObservationLayout``; without a ``scan`` field (or without
            ``beam_angles``) the stop is inactive.
    """

    def __init__(self, params: SafetyStopParams, vehicle: Any, layout: Any) -> None:
        self.params = params
        self._cur: np.ndarray | None = None  # (n, B) the newest scan of each row [m]
        self._prev: np.ndarray | None = None  # (n, B) the scan before it (NaN: none) [m]
        angles = getattr(layout, "beam_angles", None)
        field = layout.fields.get("scan")
        self.active = bool(params.enabled and field is not None and angles is not None)
        if not self.active:
            return
        angles = np.asarray(angles, dtype=np.float64)
        if angles.shape != (field.size,):
            raise ValueError(
                f"layout.beam_angles has shape {angles.shape}, the scan field {field.size} beams"
            )
        self.cos, self.sin = np.cos(angles), np.sin(angles)
        self.max_range = float(field.scale[0])
        half = 0.5 * float(vehicle.footprint_length)
        offset = float(vehicle.footprint_offset)
        self.front = max(offset + half, 0.0)  # [m] ahead of the reference point
        self.rear = max(half - offset, 0.0)  # [m] behind it
        self.half_width = 0.5 * float(vehicle.footprint_width) + params.margin
        self.steered = str(vehicle.kind) != "differential"
        self.steer_sign = -1.0 if str(vehicle.kind) == "tricycle_rear" else 1.0
        self.length = float(vehicle.wheel_base)
        self.max_speed = float(vehicle.max_speed)
        self.max_turn = float(vehicle.max_turn)

    def reset_rows(self, mask: np.ndarray | None = None) -> None:
        """Forget the held scans of the rows where ``mask (n,)`` is True (None: every row),
        as at the start of their episodes."""
        if self._cur is None:
            return
        if mask is None:
            self._cur = self._prev = None
            return
        mask = np.asarray(mask, dtype=bool).reshape(-1)
        if mask.size == 1:
            mask = np.full(self._cur.shape[0], bool(mask[0]))
        if mask.size != self._cur.shape[0]:
            self._cur = self._prev = None
            return
        self._cur[mask] = np.nan
        self._prev[mask] = np.nan

    def _returns(self, scan: np.ndarray) -> np.ndarray:
        """Where ``scan`` holds a return (0 is no data, ``max_range`` no return; NaN: no)."""
        return (scan > 0.0) & (scan < self.max_range * (1.0 - 1e-9))

    def held(self, scan: np.ndarray) -> np.ndarray:
        """``scan (n, B)`` [m] with each beam that has no return replaced by its return in
        the previous scan, if it had one (``hold_dropped``; module docstring, step 1).

        The observation repeats a scan until the next one arrives, so a row's scan counts as
        new when it differs from the one this stop saw last."""
        if not self.params.hold_dropped:
            return scan
        if self._cur is None or self._cur.shape != scan.shape:
            self._cur = np.full(scan.shape, np.nan)
            self._prev = np.full(scan.shape, np.nan)
        new = np.any(scan != self._cur, axis=1)
        if new.any():
            self._prev[new] = self._cur[new]
            self._cur[new] = scan[new]
        hold = ~self._returns(scan) & self._returns(self._prev)
        return np.where(hold, self._prev, scan)

    def gaps(self, scan: np.ndarray, v: np.ndarray, kappa: np.ndarray) -> np.ndarray:
        """The ``min_points``-th smallest gap ``(n,)`` [m] of the returns in the way of the arc
        of speed ``v (n,)`` [m/s] and curvature ``kappa (n,)`` [1/m] (inf: nothing in the way).

        ``scan (n, B)`` [m] are the ranges; the zone lies behind the robot where ``v < 0``.
        """
        back = v < 0.0
        sign = np.where(back, -1.0, 1.0)[:, None]
        hit = self._returns(scan)  # 0: no data
        x = sign * scan * self.cos  # mirrored when reversing: the motion is "forward" then
        y = scan * self.sin
        k = kappa[:, None]
        ak = np.maximum(np.abs(k), 1e-9)
        side = np.where(k >= 0.0, 1.0, -1.0)  # the arc's centre is at (0, side / |kappa|)
        # distance from the arc and arc length to the point, both finite as kappa -> 0
        lateral = np.abs(ak * (x * x + y * y) - 2.0 * side * y) / (
            1.0 + np.hypot(ak * x, ak * y * side - 1.0)
        )
        along = np.arctan2(ak * x, 1.0 - ak * y * side) / ak
        edge = np.where(back, self.rear, self.front)[:, None]
        inside = hit & (lateral <= self.half_width) & (along > 0.0)
        gap = np.where(inside, np.maximum(along - edge, 0.0), math.inf)
        m = self.params.min_points
        if m == 1:
            return gap.min(axis=1)
        if m > gap.shape[1]:
            return np.full(gap.shape[0], math.inf)
        return np.partition(gap, m - 1, axis=1)[:, m - 1]

    def apply(self, fields: dict[str, np.ndarray], action: np.ndarray) -> np.ndarray:
        """``action (n, 2)`` with its speed command scaled down for what the scan shows ahead
        (unchanged where nothing is in the way, and always when inactive). Call it once per
        control step and row: it keeps each row's last two scans for ``hold_dropped``."""
        if not self.active:
            return action
        p = self.params
        v = action[:, 0] * self.max_speed
        turn = action[:, 1] * self.max_turn
        if self.steered:
            kappa = self.steer_sign * np.tan(np.clip(turn, -1.5, 1.5)) / self.length
        else:
            kappa = turn / np.where(np.abs(v) > 1e-6, v, 1e-6)
        gap = self.gaps(self.held(np.asarray(fields["scan"], dtype=np.float64)), v, kappa)
        slow = np.maximum(p.slow_distance, p.stop_distance + np.abs(v) * p.time_to_collision)
        scale = np.clip((gap - p.stop_distance) / (slow - p.stop_distance), 0.0, 1.0)
        scaled = np.where(np.abs(v * scale) < p.creep_speed, 0.0, action[:, 0] * scale)
        out = action.copy()
        out[:, 0] = np.where(scale < 1.0, scaled, action[:, 0])
        return out

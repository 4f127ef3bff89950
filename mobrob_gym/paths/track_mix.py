"""Seeded training tracks of several kinds: self-crossing loops, bends at the turning limit,
corners, and a weighted mix of them.

The benchmark's held-out tracks (``figure_eight``, ``hairpin``, ``zigzag``, ...) test
geometry that the plain random tracks (:func:`~mobrob_gym.paths.random_track`) never show: a
track that crosses itself, bends as tight as the vehicle can turn, corners. The kinds here
draw that geometry at random, so a policy can be trained on it without ever seeing a test
track (every shape parameter is drawn from a continuous range, and the crossing loops are
asymmetric in general, unlike the suite's symmetric ``figure_eight``).

Kinds (:data:`TRACK_MIX_KINDS`), each a function of ``(rng, min_turn_radius, bounds,
corridor, ...)``:

- ``smooth``: :func:`random_track` as the env draws it (arcs of 1-3 times the radius);
- ``tight``: :func:`random_track` with arcs of 1-1.25 times the radius turning 60-200 deg
  (bends at the turning limit);
- ``corners``: :func:`random_polyline_track`; for a vehicle with ``min_turn_radius > 0``
  every corner is rounded by an arc of exactly that radius (:func:`fillet_path`), so the
  track stays drivable; sharp corners otherwise;
- ``figure_eight``: :func:`random_figure_eight`, a closed loop of two lobes of different
  radii joined by two straight legs that cross.

Every kind keeps ``|curvature| <= 1 / min_turn_radius`` (``min_turn_radius`` is what the
caller passes: the vehicle's, times a margin). Same Generator state, same track.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from mobrob_gym.config import check_nonneg, check_positive
from mobrob_gym.paths.builders import chain_path, fillet_path
from mobrob_gym.paths.path import Path
from mobrob_gym.paths.random_tracks import random_polyline_track, random_track

__all__ = [
    "TRACK_MIX_KINDS",
    "check_kind_weights",
    "random_figure_eight",
    "random_kind_track",
    "random_mixed_track",
]

_MAX_DRAWS = 200  # figure-eight draws before giving up [-]


def random_figure_eight(
    rng: np.random.Generator,
    *,
    min_turn_radius: float = 1.0,
    bounds: Sequence[float] = (-6.0, -6.0, 6.0, 6.0),
    corridor: float = 0.5,
    margin: float = 0.0,
    radius_factor: Sequence[float] = (1.0, 1.8),
    crossing_deg: Sequence[float] = (30.0, 120.0),
) -> Path:
    """A closed, self-crossing loop starting at its crossing point (the origin of the chain).

    Two lobes: arcs of radii ``r1, r2 = min_turn_radius * radius_factor`` (drawn apart, so
    the loop is asymmetric in general) around centres ``D`` [m] apart, joined by the two
    inner tangent lines, which cross at the angle ``crossing_deg`` [deg] (drawn);
    ``D = (r1 + r2) / sin(crossing / 2)``. The loop is turned by a random heading, mirrored
    at random (which lobe comes first) and placed with its crossing at a random point such
    that the whole loop, widened by ``corridor + margin`` [m], fits in ``bounds``
    ``(xmin, ymin, xmax, ymax)`` [m]. Raises ``ValueError`` when no draw fits.
    """
    r_min = check_positive("min_turn_radius", min_turn_radius, "m")
    inset = check_nonneg("corridor", corridor, "m") + check_nonneg("margin", margin, "m")
    f_lo, f_hi = (float(v) for v in radius_factor)
    a_lo, a_hi = (math.radians(float(v)) for v in crossing_deg)
    if not 1.0 <= f_lo <= f_hi:
        raise ValueError(f"radius_factor must satisfy 1 <= min <= max [-], got {radius_factor!r}")
    if not 0.0 < a_lo <= a_hi < math.pi:
        raise ValueError(
            f"crossing_deg must satisfy 0 < min <= max < 180 [deg], got {crossing_deg!r}"
        )
    x0, y0, x1, y1 = (float(v) for v in bounds)
    for _ in range(_MAX_DRAWS):
        r1, r2 = r_min * rng.uniform(f_lo, f_hi, size=2)
        alpha = 0.5 * rng.uniform(a_lo, a_hi)  # half the crossing angle [rad]
        heading = rng.uniform(-math.pi, math.pi)
        side = 1.0 if rng.random() < 0.5 else -1.0
        u, v = rng.random(2)  # where the crossing goes inside the room left [-]
        dist = (r1 + r2) / math.sin(alpha)
        leg1 = dist * r1 / (r1 + r2) * math.cos(alpha)  # crossing to the tangent point
        leg2 = dist * r2 / (r1 + r2) * math.cos(alpha)
        turn = math.pi + 2.0 * alpha
        pieces = [
            ("line", leg1),
            ("arc", r1, -side * turn),
            ("line", leg1 + leg2),
            ("arc", r2, side * turn),
            ("line", leg2),
        ]
        path = chain_path((0.0, 0.0, heading), pieces, closed=True, corridor=corridor)
        bx0, by0, bx1, by1 = path.bounds
        room_x = (x1 - inset - bx1) - (x0 + inset - bx0)
        room_y = (y1 - inset - by1) - (y0 + inset - by0)
        if room_x < 0.0 or room_y < 0.0:
            continue
        cx = x0 + inset - bx0 + u * room_x
        cy = y0 + inset - by0 + v * room_y
        return chain_path((cx, cy, heading), pieces, closed=True, corridor=corridor)
    raise ValueError(
        f"could not fit a figure-eight with min_turn_radius {r_min} m inside bounds "
        f"{tuple(bounds)} (corridor + margin {inset} m) in {_MAX_DRAWS} draws; enlarge the "
        "bounds or lower radius_factor"
    )


def _smooth(rng, r, bounds, corridor, length, **room):
    return random_track(
        rng, min_turn_radius=r, length=length, bounds=bounds, corridor=corridor, **room
    )


def _tight(rng, r, bounds, corridor, length, **room):
    return random_track(
        rng,
        min_turn_radius=r,
        length=length,
        bounds=bounds,
        corridor=corridor,
        radius_factor=(1.0, 1.25),
        turn_deg=(60.0, 200.0),
        **room,
    )


def _corners(rng, r, bounds, corridor, length, sharp_ok=False, **room):
    if sharp_ok:
        return random_polyline_track(rng, length=length, bounds=bounds, corridor=corridor, **room)
    # each leg must hold the tangent lengths r * tan(turn / 2) <= r of both its corners
    legs = (2.2 * r, 2.2 * r + 2.0)
    pts_path = random_polyline_track(
        rng,
        length=length,
        bounds=bounds,
        corridor=corridor,
        segment_length=legs,
        turn_deg=(30.0, 90.0),
        **room,
    )
    return fillet_path(pts_path.vertices, r, corridor=corridor)


def _figure_eight(rng, r, bounds, corridor, length, margin=0.0, **_room):
    return random_figure_eight(rng, min_turn_radius=r, bounds=bounds, corridor=corridor,
                               margin=margin)  # fmt: skip


#: the kinds of :func:`random_kind_track` (module docstring)
TRACK_MIX_KINDS: dict[str, Callable[..., Path]] = {
    "smooth": _smooth,
    "tight": _tight,
    "corners": _corners,
    "figure_eight": _figure_eight,
}


def random_kind_track(
    kind: str,
    rng: np.random.Generator,
    *,
    min_turn_radius: float,
    bounds: Sequence[float],
    corridor: float = 0.5,
    length: float = 10.0,
    sharp_corners: bool = False,
    margin: float = 0.0,
    self_clearance: float | None = None,
) -> Path:
    """One track of ``kind`` (:data:`TRACK_MIX_KINDS`): ``length`` [m] (open kinds; the
    figure-eight is as long as its drawn lobes make it), curvature at most
    ``1 / min_turn_radius`` [1/m]; ``sharp_corners``: the ``corners`` kind keeps sharp
    corners (for a vehicle that turns on the spot). ``margin`` and ``self_clearance`` [m] as
    in :func:`random_track`."""
    if kind not in TRACK_MIX_KINDS:
        from mobrob_gym.config import closest_key_hint

        raise ValueError(f"unknown track kind {kind!r}" + closest_key_hint(kind, TRACK_MIX_KINDS))
    r = check_positive("min_turn_radius", min_turn_radius, "m")
    room: dict[str, Any] = {"margin": margin, "self_clearance": self_clearance}
    if kind == "corners":
        room["sharp_ok"] = sharp_corners
    path = TRACK_MIX_KINDS[kind](rng, r, bounds, corridor, length, **room)
    path.name = f"random_{kind}"
    return path


def check_kind_weights(weights: Mapping[str, float]) -> dict[str, float]:
    """``weights`` (kind -> relative weight [-]) checked: known kinds, >= 0, a positive sum."""
    out: dict[str, float] = {}
    for kind, w in dict(weights).items():
        if kind not in TRACK_MIX_KINDS:
            from mobrob_gym.config import closest_key_hint

            raise ValueError(
                f"track kind weights: unknown kind {kind!r}"
                + closest_key_hint(str(kind), TRACK_MIX_KINDS)
            )
        if isinstance(w, bool) or not isinstance(w, int | float) or not w >= 0.0:
            raise ValueError(f"track kind weight {kind} must be a number >= 0 [-], got {w!r}")
        out[kind] = float(w)
    if not out or sum(out.values()) <= 0.0:
        raise ValueError(f"track kind weights must have a positive sum, got {dict(weights)!r}")
    return out


def random_mixed_track(
    rng: np.random.Generator, weights: Mapping[str, float], **kwargs: Any
) -> Path:
    """A track of a kind drawn with probability proportional to ``weights`` (kind -> weight
    [-]), then drawn by :func:`random_kind_track` (``kwargs``) from the same ``rng``."""
    w = check_kind_weights(weights)
    kinds = list(w)
    p = np.array([w[k] for k in kinds]) / sum(w.values())
    kind = kinds[int(rng.choice(len(kinds), p=p))]
    return random_kind_track(kind, rng, **kwargs)

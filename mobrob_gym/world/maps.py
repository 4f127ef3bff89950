"""Maps: wall segments, landmarks (beacons), bounds, the navigable region; generators from a path.

A :class:`Map` holds

- ``walls`` ``(W, 4)`` float64 ``[x1, y1, x2, y2]`` [m]: the segments the robot collides with and
  the scanner sees (pymunk static segments in the world);
- ``landmarks`` ``(L, 2)`` [m]: beacon positions (points, not obstacles);
- ``bounds`` ``(xmin, ymin, xmax, ymax)`` [m]: the box everything lives in;
- ``region``: closed polygons (rings, each ``(K, 2)`` [m], first vertex not repeated) under the
  even-odd rule: the navigable region is the set of points inside an odd number of rings (the
  inside of a corridor, a floor plan minus its furniture). No rings: the whole bounds.

**Free space** (:meth:`Map.is_free`): a point is free iff it lies strictly inside ``bounds``,
inside the navigable region, and strictly farther than ``clearance`` [m] from every wall.

Generators build a map around a path (anything with ``sample(ds) -> (s, points (M, 2))``,
``closed`` and ``corridor``, such as :class:`mobrob_gym.paths.Path`, or a centre line ``(M, 2)``
array with ``closed=``): :func:`corridor_map`, :func:`rooms_map`, :func:`open_map`,
:func:`symmetric_map`, and the dispatcher :func:`make_map`. Every one places ``n_landmarks``
beacons along or near the path. Load and save: :mod:`mobrob_gym.world.map_io`.

This module is the public entry point; the code lives in

- :mod:`mobrob_gym.world.map_model`: the :class:`Map` (validation, free space, rotation);
- :mod:`mobrob_gym.world.map_geometry`: distances to segments, even-odd rings, the centre line
  and its offset outline;
- :mod:`mobrob_gym.world.map_generators`: the generators, :data:`MAP_KINDS` and :func:`make_map`.
"""

from __future__ import annotations

from mobrob_gym.world.map_generators import (
    MAP_KINDS,
    corridor_map,
    make_map,
    open_map,
    rooms_map,
    symmetric_map,
)
from mobrob_gym.world.map_geometry import centre_line, point_segment_distance
from mobrob_gym.world.map_model import Map

__all__ = [
    "MAP_KINDS",
    "Map",
    "centre_line",
    "corridor_map",
    "make_map",
    "open_map",
    "point_segment_distance",
    "rooms_map",
    "symmetric_map",
]

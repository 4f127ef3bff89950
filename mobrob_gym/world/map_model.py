"""The :class:`Map`: walls, landmarks (beacons), bounds and the navigable region of one world.

See :mod:`mobrob_gym.world.maps` for the fields and the free-space rule; the generators that
build a map around a path live in :mod:`mobrob_gym.world.map_generators`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobrob_gym.config import check_in_range, check_nonneg
from mobrob_gym.world.map_geometry import inside_even_odd, point_segment_distance, ring_edges

__all__ = ["Map", "sample_free_points"]


def _as_array(name: str, value: Any, cols: int, unit: str = "m") -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be an (N, {cols}) array of numbers [{unit}]: {exc}"
        ) from None
    if arr.size == 0:
        arr = arr.reshape(0, cols)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ValueError(f"{name} must be an (N, {cols}) array [{unit}], got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] must be finite [{unit}], got {arr[i].tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Map:
    """Walls, landmarks, bounds and navigable region of one world (see the module docstring).

    Validated on construction: non-finite or zero-length walls, non-finite landmarks or ring
    vertices, rings with fewer than 3 vertices and inverted bounds raise ``ValueError`` naming
    the field and index. Arrays are stored read-only.
    """

    walls: np.ndarray  # (W, 4) [x1, y1, x2, y2] [m]
    landmarks: np.ndarray  # (L, 2) beacon positions [m]
    bounds: tuple[float, float, float, float]  # (xmin, ymin, xmax, ymax) [m]
    name: str = "map"
    region: tuple[np.ndarray, ...] = field(default=())  # even-odd rings, each (K, 2) [m]

    def __post_init__(self) -> None:
        walls = _as_array("walls", self.walls, 4)
        length = np.hypot(walls[:, 2] - walls[:, 0], walls[:, 3] - walls[:, 1])
        short = np.flatnonzero(length <= 1e-9)
        if short.size:
            i = int(short[0])
            raise ValueError(
                f"walls[{i}] has zero length: {walls[i].tolist()} [m] (drop it or move an end)"
            )
        landmarks = _as_array("landmarks", self.landmarks, 2)
        b = self.bounds
        if isinstance(b, str | bytes) or not hasattr(b, "__len__") or len(b) != 4:
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) [m], got {b!r}")
        names = ("xmin", "ymin", "xmax", "ymax")
        bounds = tuple(
            check_in_range(f"bounds.{n}", v, -1e12, 1e12, "m")
            for n, v in zip(names, b, strict=True)
        )
        if not (bounds[0] < bounds[2] and bounds[1] < bounds[3]):
            raise ValueError(
                f"bounds must have xmin < xmax and ymin < ymax [m], got {list(bounds)} "
                "(are the corners swapped?)"
            )
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        if isinstance(self.region, np.ndarray) and self.region.ndim == 2:
            raise ValueError("region must be a sequence of rings (K, 2), not one array")
        rings = []
        for i, ring in enumerate(self.region):
            r = _as_array(f"region[{i}]", ring, 2)
            if r.shape[0] < 3:
                raise ValueError(f"region[{i}] must have at least 3 vertices, got {r.shape[0]}")
            rings.append(r)
        object.__setattr__(self, "walls", walls)
        object.__setattr__(self, "landmarks", landmarks)
        object.__setattr__(self, "bounds", bounds)
        object.__setattr__(self, "region", tuple(rings))
        object.__setattr__(self, "_region_edges", ring_edges(rings))

    def __repr__(self) -> str:
        return (
            f"Map(name={self.name!r}, walls={self.walls.shape[0]}, "
            f"landmarks={self.landmarks.shape[0]}, bounds={self.bounds}, "
            f"region={len(self.region)} rings)"
        )

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        """Distance ``(M,)`` [m] from each point ``(M, 2)`` to the nearest wall (inf: none)."""
        return point_segment_distance(points, self.walls)

    def in_region(self, points: np.ndarray) -> np.ndarray:
        """``(M,)`` bool: inside the navigable region (even-odd over ``region``; no rings: all)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if not self.region:
            return np.ones(p.shape[0], dtype=bool)
        return inside_even_odd(p, self._region_edges)

    def is_free(self, points: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        """``(M,)`` bool: strictly inside bounds, in the region, > ``clearance`` [m] from walls."""
        check_nonneg("clearance", clearance, "m")
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        xmin, ymin, xmax, ymax = self.bounds
        ok = (p[:, 0] > xmin) & (p[:, 0] < xmax) & (p[:, 1] > ymin) & (p[:, 1] < ymax)
        ok &= np.isfinite(p).all(axis=1)
        idx = np.flatnonzero(ok)
        if idx.size:
            sub = self.in_region(p[idx])
            idx = idx[sub]
            ok[:] = False
            ok[idx[self.distance_to_walls(p[idx]) > clearance]] = True
        return ok

    def free_space_sample(
        self, rng: np.random.Generator, n: int, clearance: float = 0.0
    ) -> np.ndarray:
        """``n`` points ``(n, 2)`` [m] uniform over free space (rejection sampling in bounds).

        Raises ``ValueError`` if no free point turns up (no free space at this clearance) or
        the free fraction is too small to fill ``n`` within the draw budget.
        """

        def free(pts: np.ndarray, need: int) -> np.ndarray:
            return pts[self.is_free(pts, clearance)]

        return sample_free_points(rng, n, self.bounds, free, self.name, clearance)

    def rotated(self, angle: float, about: tuple[float, float] = (0.0, 0.0)) -> Map:
        """This map rotated by ``angle`` [rad] about the point ``about`` [m]."""
        c, s = math.cos(angle), math.sin(angle)
        cx, cy = float(about[0]), float(about[1])

        def rot(p: np.ndarray) -> np.ndarray:
            x, y = p[..., 0] - cx, p[..., 1] - cy
            return np.stack((cx + c * x - s * y, cy + s * x + c * y), axis=-1)

        walls = rot(self.walls.reshape(-1, 2, 2)).reshape(-1, 4)
        corners = rot(
            np.array(
                (
                    (self.bounds[0], self.bounds[1]),
                    (self.bounds[2], self.bounds[3]),
                    (self.bounds[0], self.bounds[3]),
                    (self.bounds[2], self.bounds[1]),
                )
            )
        )
        bounds = (*corners.min(axis=0), *corners.max(axis=0))
        return Map(
            walls, rot(self.landmarks), bounds, self.name, tuple(rot(r) for r in self.region)
        )


def sample_free_points(
    rng: np.random.Generator,
    n: int,
    bounds: tuple[float, float, float, float],
    free_points: Callable[[np.ndarray, int], np.ndarray],
    name: str,
    clearance: float,
) -> np.ndarray:
    """The rejection loop of :meth:`Map.free_space_sample`: ``n`` points ``(n, 2)`` [m].

    Draws batches of ``max(256, 4 * missing)`` uniform points in ``bounds`` (x then y) until
    ``n`` are free; ``free_points(batch, need)`` returns the batch's free points in order (at
    least the first ``need`` of them when it has that many; the rest may be left out).
    The fast sampler of :mod:`mobrob_gym.localisation.free_space` calls this very loop, so
    both give the same points from the same Generator. ``name`` and ``clearance`` [m] are for
    the errors (no free point, or too few within the draw budget).
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    xmin, ymin, xmax, ymax = bounds
    got: list[np.ndarray] = []
    have, drawn = 0, 0
    budget = 200 * max(n, 1) + 20_000
    while have < n:
        batch = max(256, 4 * (n - have))
        pts = np.column_stack((rng.uniform(xmin, xmax, batch), rng.uniform(ymin, ymax, batch)))
        good = free_points(pts, n - have)
        got.append(good)
        have += good.shape[0]
        drawn += batch
        if have < n and drawn >= budget:
            if have == 0:
                raise ValueError(
                    f"map {name!r} has no free space with clearance {clearance} [m] "
                    f"(0 of {drawn} samples in bounds {bounds} were free); "
                    "lower the clearance or check the walls and region"
                )
            raise ValueError(
                f"map {name!r}: only {have} of {drawn} samples free with clearance "
                f"{clearance} [m]; too little free space to draw {n} points"
            )
    return np.concatenate(got)[:n] if got else np.zeros((0, 2))

"""Likelihood field of a wall map: distance to the nearest wall and a per-cell beam log-likelihood.

The field is a regular grid of square cells (side ``resolution`` [m]) over the map's bounds plus
a margin of ``margin`` [m] on every side (the scan model uses ``max_range`` plus two cells, so
every beam end point of a particle inside the bounds falls on the grid). Construction:

1. the distance stored for a cell is the exact distance from its centre to the nearest wall
   ``(W, 4) [x1, y1, x2, y2]``, **capped** at ``far_distance`` [m]: beyond it the Gaussian
   term is below ``1e-13`` of the ``z_rand`` floor, so the table holds the floor there to
   float32 precision whatever the distance. So each wall only needs the cells within the cap
   of it: :func:`stamp_wall_distances` (compiled) visits, per wall, the cells of its bounding
   box grown by the cap and keeps the smallest exact point-segment distance. That runs on
   the sub-grid around the walls reaching ``far_distance`` (plus two cells) beyond them; the
   rest of the grid (most of the ``max_range`` margin) is the cap. The field is built with
   :func:`stamp_wall_distances_tiled`, the same floats with fewer pairs: per block of 8 x 8
   cells it keeps only the walls that can be the nearest of one of its cells (a wall farther
   from the block's centre, less the block's half-diagonal, than the cap or than another
   wall plus the half-diagonal is never the nearest), so a cell visits a few walls instead
   of every wall whose grown box covers it (2 to 4 times fewer operations on the v1 corridor
   maps; ``tests/localisation/test_field_tiling.py`` compares the two bit for bit). Inside a
   block it runs wall by wall over the cells (the per-wall start, direction and inverse
   squared length made once per field), which the compiler vectorises: the least of the same
   squared distances, 1.2x faster per field than cell by cell. (An EDT
   to the rasterised walls, as before, was 2.5 times slower and off by up to a cell near
   wall junctions.)
2. a flat float32 table holds, per cell, the log of a robust mixture (Thrun et al.,
   *Probabilistic Robotics*, ch. 6.4; ROS AMCL's ``likelihood_field`` model)::

       log( z_hit * N(d; 0, sigma_hit) + z_rand / max_range ) * beam_exponent

   ``N`` is the normalised Gaussian density [1/m]; the ``z_rand`` floor means one bad beam
   (an obstacle not on the map, a glass wall) costs a bounded amount and never zeroes a
   particle. ``beam_exponent`` < 1 tempers the assumption that beams are independent.

A map without walls gives an infinite distance everywhere and a flat (uninformative) table.

Size: the grid covers the whole extent, so it is capped at :data:`MAX_CELLS` cells (it keeps
12 bytes a cell, about 25 at the peak of its construction; 20 M cells take about 2.5 s): a
larger one raises ``ValueError`` before anything is allocated, naming the extent, the cell
count and the limit. At the default 5 cm cells and 6 m scanner range (a 6.1 m margin on every
side) that is about 50,000 m^2 of grid: a map of about 210 m x 210 m, or a straight track of
about 3 km (a 20 km one is refused). Coarser cells (``resolution``; the env's
``localiser.mcl.scan.resolution``) take larger maps: 10 cm cells four times the area.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.config import check_in_range, check_nonneg, check_positive
from mobrob_gym.jit import kernel

__all__ = [
    "LikelihoodField",
    "cached_field",
    "field_key",
    "likelihood_field_for",
    "stamp_wall_distances",
    "stamp_wall_distances_tiled",
]

MAX_CELLS = 20_000_000  # cells of one field [-] (about 240 MB kept, 500 MB while built)


@kernel
def stamp_wall_distances(
    walls: np.ndarray, sx0: float, sy0: float, res: float, cap: float, dist: np.ndarray
) -> None:
    """``dist[iy, ix] = min(dist[iy, ix], distance from the centre of cell (iy, ix) to the
    nearest wall)`` for every cell within ``cap`` [m] of a wall (each wall visits the cells of
    its bounding box grown by ``cap``); cell ``(iy, ix)`` has its centre at ``(sx0 + (ix +
    0.5) res, sy0 + (iy + 0.5) res)`` [m]. Exact point-segment distances (compiled)."""
    ny, nx = dist.shape
    d2 = dist * dist  # squared distances while stamping: no square root per cell
    for w in range(walls.shape[0]):
        ax, ay, bx, by = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        inv = 1.0 / length2 if length2 > 0.0 else 0.0
        jx0 = max(0, math.floor((min(ax, bx) - cap - sx0) / res))
        jx1 = min(nx, math.ceil((max(ax, bx) + cap - sx0) / res) + 1)
        jy0 = max(0, math.floor((min(ay, by) - cap - sy0) / res))
        jy1 = min(ny, math.ceil((max(ay, by) + cap - sy0) / res) + 1)
        for iy in range(jy0, jy1):
            ry = sy0 + (iy + 0.5) * res - ay
            row = d2[iy]
            for ix in range(jx0, jx1):
                rx = sx0 + (ix + 0.5) * res - ax
                t = min(max((rx * dx + ry * dy) * inv, 0.0), 1.0)
                ex, ey = rx - t * dx, ry - t * dy
                e = ex * ex + ey * ey
                if e < row[ix]:
                    row[ix] = e
    dist[:, :] = np.sqrt(d2)


_TILE = 8  # cells per side of the tiles that prune the walls in stamp_wall_distances_tiled [-]
_PRUNE_GUARD = 1e-9  # [m] a wall is pruned only when this much farther (float rounding)


@kernel
def stamp_wall_distances_tiled(
    walls: np.ndarray,
    sx0: float,
    sy0: float,
    res: float,
    cap: float,
    dist: np.ndarray,
    tile: int,
    keep: np.ndarray,
    near: np.ndarray,
) -> None:
    """``dist[iy, ix]`` = :func:`stamp_wall_distances` of a ``dist`` filled with ``cap`` (the
    same floats: the square root of the least of ``cap**2`` and the squared distances),
    visiting per cell only the walls that can be its nearest. Per ``tile`` x ``tile`` block
    of cells, with ``c`` the centre and ``h`` the half-diagonal of the block's cell centres
    (a distance moves by at most ``h`` inside the block): a wall whose bounding box lies
    farther than ``cap + h`` from ``c``, or whose distance from ``c`` less ``h`` exceeds the
    least distance from ``c`` plus ``h``, is farther from every cell of the block than
    ``cap`` or than another wall, and is skipped. ``keep`` (W,) int64 and ``near`` (W,)
    float64: work space."""
    ny, nx = dist.shape
    n_walls = walls.shape[0]
    cap2 = cap * cap
    best = np.empty((tile, tile))  # the block's least squared distances
    rows = np.empty((n_walls, 5))  # per wall: start, direction, 1 / squared length
    for w in range(n_walls):
        dx, dy = walls[w, 2] - walls[w, 0], walls[w, 3] - walls[w, 1]
        length2 = dx * dx + dy * dy
        rows[w, 0], rows[w, 1], rows[w, 2], rows[w, 3] = walls[w, 0], walls[w, 1], dx, dy
        rows[w, 4] = 1.0 / length2 if length2 > 0.0 else 0.0
    for ty in range(0, ny, tile):
        ty1 = min(ny, ty + tile)
        for tx in range(0, nx, tile):
            tx1 = min(nx, tx + tile)
            # the block's cell centres: a rectangle of centre (cx, cy), half-diagonal h
            lx = sx0 + (tx + 0.5) * res
            hx = sx0 + (tx1 - 0.5) * res
            ly = sy0 + (ty + 0.5) * res
            hy = sy0 + (ty1 - 0.5) * res
            cx = 0.5 * (lx + hx)
            cy = 0.5 * (ly + hy)
            h = 0.5 * math.hypot(hx - lx, hy - ly) + _PRUNE_GUARD
            reach = cap + h + _PRUNE_GUARD
            upper = reach  # no wall nearer: every cell of the block keeps cap
            n_near = 0
            for w in range(n_walls):
                ax, ay, bx, by = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
                gx = max(min(ax, bx) - cx, cx - max(ax, bx), 0.0)
                gy = max(min(ay, by) - cy, cy - max(ay, by), 0.0)
                if gx > reach or gy > reach or gx * gx + gy * gy > reach * reach:
                    continue  # the bounding box: farther than cap from every cell
                dx, dy = bx - ax, by - ay
                length2 = dx * dx + dy * dy
                inv = 1.0 / length2 if length2 > 0.0 else 0.0
                rx, ry = cx - ax, cy - ay
                t = min(max((rx * dx + ry * dy) * inv, 0.0), 1.0)
                d = math.hypot(rx - t * dx, ry - t * dy)
                keep[n_near] = w
                near[n_near] = d
                n_near += 1
                if d + h < upper:
                    upper = d + h
            n_keep = 0
            for q in range(n_near):
                if near[q] - h <= upper:
                    keep[n_keep] = keep[q]
                    n_keep += 1
            # wall by wall over the block's cells (the least of the same squared distances:
            # a minimum does not depend on the order; the cells' loop vectorises)
            best[:, :] = cap2
            for q in range(n_keep):
                w = keep[q]
                ax, ay = rows[w, 0], rows[w, 1]
                dx, dy, inv = rows[w, 2], rows[w, 3], rows[w, 4]
                for iy in range(ty, ty1):
                    ry = sy0 + (iy + 0.5) * res - ay
                    row = best[iy - ty]
                    for ix in range(tx, tx1):
                        rx = sx0 + (ix + 0.5) * res - ax
                        t = min(max((rx * dx + ry * dy) * inv, 0.0), 1.0)
                        ex, ey = rx - t * dx, ry - t * dy
                        row[ix - tx] = min(row[ix - tx], ex * ex + ey * ey)
            for iy in range(ty, ty1):
                for ix in range(tx, tx1):
                    dist[iy, ix] = math.sqrt(best[iy - ty, ix - tx])


def _as_walls(walls: np.ndarray) -> np.ndarray:
    w = np.asarray(walls, dtype=np.float64).reshape(-1, 4) if np.size(walls) else np.zeros((0, 4))
    if not np.all(np.isfinite(w)):
        raise ValueError("walls contain NaN or inf; walls must be (W, 4) [x1, y1, x2, y2] in [m]")
    return w


class LikelihoodField:
    """Distance-to-wall grid and per-cell beam log-likelihood table of a wall map.

    Attributes: ``resolution`` [m], ``origin`` (x0, y0) [m] of the grid's lower-left corner,
    ``shape`` (ny, nx), ``distance`` (ny, nx) float64 [m] (cell-centre distance to the nearest
    wall, capped at ``far_distance``; inf everywhere without walls), ``log_table`` flat
    float32 (ny * nx,) [log(1/m)], index ``iy * nx + ix``,
    ``log_floor`` the table value far from every wall, ``far_distance`` [m] the cap on the
    stored distances (see the module docstring), ``key`` a hashable summary of the walls,
    bounds and parameters (two fields with equal keys are equal).
    """

    def __init__(
        self,
        walls: np.ndarray,
        bounds: tuple[float, float, float, float],
        *,
        max_range: float,
        resolution: float = 0.05,
        margin: float | None = None,
        sigma_hit: float = 0.2,
        z_hit: float = 0.9,
        z_rand: float = 0.1,
        beam_exponent: float = 1.0,
    ) -> None:
        self.resolution = check_positive("resolution", resolution, "m")
        self.max_range = check_positive("max_range", max_range, "m")
        self.sigma_hit = check_positive("sigma_hit", sigma_hit, "m")
        self.z_hit = check_in_range("z_hit", z_hit, 0.0, 1.0)
        self.z_rand = check_in_range("z_rand", z_rand, 0.0, 1.0)
        if self.z_rand <= 0.0:
            raise ValueError("z_rand must be > 0 [-] so that one bad beam cannot zero a particle")
        self.beam_exponent = check_positive("beam_exponent", beam_exponent)
        if margin is None:
            margin = self.max_range + 2.0 * self.resolution
        self.margin = check_nonneg("margin", margin, "m")
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(
                f"bounds must be (xmin, ymin, xmax, ymax) with max > min, got {bounds}"
            )
        self.bounds = (xmin, ymin, xmax, ymax)
        res = self.resolution
        self.origin = (xmin - self.margin, ymin - self.margin)
        nx = math.ceil((xmax - xmin + 2.0 * self.margin) / res) + 1
        ny = math.ceil((ymax - ymin + 2.0 * self.margin) / res) + 1
        if nx * ny > MAX_CELLS:
            raise ValueError(
                f"the likelihood field of a {xmax - xmin:.6g} x {ymax - ymin:.6g} m map (plus "
                f"a {self.margin:.6g} m margin) at resolution {res} m has {nx} x {ny} = "
                f"{nx * ny} cells, above the limit of {MAX_CELLS}; raise resolution [m] "
                f"(localiser.mcl.scan.resolution), lower the scanner's max_range [m] "
                f"(sensors.scanner.max_range) or use a smaller map"
            )
        self.shape = (ny, nx)
        self.walls = _as_walls(walls)
        self.key = self.make_key(
            self.walls, self.bounds, self.max_range, res, self.margin, self.sigma_hit,
            self.z_hit, self.z_rand, self.beam_exponent,
        )  # fmt: skip
        self.far_distance = self._far_distance()
        self.distance, (iy0, iy1, ix0, ix1) = self._distance_grid()
        table = np.full((ny, nx), self._log_likelihood(self.far_distance), dtype=np.float32)
        table[iy0:iy1, ix0:ix1] = self._log_likelihood(self.distance[iy0:iy1, ix0:ix1])
        self.log_table = table.ravel()
        self.log_floor = float(self._log_likelihood(np.array([np.inf]))[0])

    @staticmethod
    def make_key(walls: np.ndarray, bounds, max_range, resolution, margin, *params) -> tuple:
        """The :attr:`key` of a field built from these arguments (``margin`` None: default)."""
        w = _as_walls(walls)
        if margin is None:
            margin = float(max_range) + 2.0 * float(resolution)
        head = (w.shape, w.tobytes(), tuple(float(b) for b in bounds), float(max_range))
        return (*head, float(resolution), float(margin), *(float(p) for p in params))

    def _far_distance(self) -> float:
        """Distance [m] beyond which ``z_hit * N(d)`` < 1e-13 of the floor ``z_rand/max_range``."""
        s = self.sigma_hit
        peak = self.z_hit / (s * math.sqrt(2.0 * math.pi))
        ratio = peak / (1e-13 * self.z_rand / self.max_range)
        return s * math.sqrt(2.0 * math.log(ratio)) if ratio > 1.0 else 0.0

    # -- construction -----------------------------------------------------------------------
    def _cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        ny, nx = self.shape
        x0, y0 = self.origin
        res = self.resolution
        return x0 + (np.arange(nx) + 0.5) * res, y0 + (np.arange(ny) + 0.5) * res

    def _distance_grid(self) -> tuple[np.ndarray, tuple[int, int, int, int]]:
        """Capped distances (ny, nx) and the sub-grid (iy0, iy1, ix0, ix1) they were computed on."""
        ny, nx = self.shape
        walls = self.walls
        cap = self.far_distance
        res = self.resolution
        x0, y0 = self.origin
        if walls.shape[0] == 0:
            return np.full((ny, nx), np.inf), (0, 0, 0, 0)
        # the sub-grid: the walls' bounding box plus the cap and two cells on every side
        reach = cap + 2.0 * res
        ix0 = max(0, math.floor((walls[:, 0::2].min() - reach - x0) / res))
        ix1 = min(nx, math.ceil((walls[:, 0::2].max() + reach - x0) / res) + 1)
        iy0 = max(0, math.floor((walls[:, 1::2].min() - reach - y0) / res))
        iy1 = min(ny, math.ceil((walls[:, 1::2].max() + reach - y0) / res) + 1)
        dist = np.full((ny, nx), cap)
        if ix1 <= ix0 or iy1 <= iy0:
            return dist, (0, 0, 0, 0)
        sub = np.empty((iy1 - iy0, ix1 - ix0))
        keep = np.empty(walls.shape[0], dtype=np.int64)
        near = np.empty(walls.shape[0])
        stamp_wall_distances_tiled(
            walls, x0 + ix0 * res, y0 + iy0 * res, res, cap, sub, _TILE, keep, near
        )
        dist[iy0:iy1, ix0:ix1] = sub
        return dist, (iy0, iy1, ix0, ix1)

    def _log_likelihood(self, d: np.ndarray) -> np.ndarray:
        s = self.sigma_hit
        with np.errstate(over="ignore"):
            gauss = np.exp(-0.5 * (d / s) ** 2) / (s * math.sqrt(2.0 * math.pi))
        return self.beam_exponent * np.log(self.z_hit * gauss + self.z_rand / self.max_range)

    # -- queries ----------------------------------------------------------------------------
    def cell_index(self, points: np.ndarray) -> np.ndarray:
        """Flat cell index ``iy * nx + ix`` of points ``(M, 2)`` [m], clamped onto the grid."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        ny, nx = self.shape
        ix = np.clip(np.floor((p[:, 0] - self.origin[0]) / self.resolution), 0, nx - 1)
        iy = np.clip(np.floor((p[:, 1] - self.origin[1]) / self.resolution), 0, ny - 1)
        return iy.astype(np.int64) * nx + ix.astype(np.int64)

    def distance_at(self, points: np.ndarray) -> np.ndarray:
        """Distance [m] to the nearest wall, capped at ``far_distance``, at points ``(M, 2)``
        (cell lookup, clamped onto the grid)."""
        return self.distance.ravel()[self.cell_index(points)]

    def log_likelihood_at(self, points: np.ndarray) -> np.ndarray:
        """Per-beam log-likelihood at beam end points ``(M, 2)`` [m] (cell lookup, clamped)."""
        return self.log_table[self.cell_index(points)].astype(np.float64)


# -- the fields MCL builds, and their cache ---------------------------------------------------
def likelihood_field_for(map: Any, max_range: float, config: Any) -> LikelihoodField:
    """The likelihood field MCL builds for ``map`` (walls, bounds), a scanner of ``max_range``
    [m] and ``config.scan`` (an :class:`~mobrob_gym.localisation.config.MclConfig`); build
    once and hand it to several localisers of the same map."""
    s = config.scan
    return LikelihoodField(
        map.walls,
        map.bounds,
        max_range=float(max_range),
        resolution=s.resolution,
        sigma_hit=s.sigma_hit,
        z_hit=s.z_hit,
        z_rand=s.z_rand,
        beam_exponent=s.beam_exponent,
    )


def field_key(map: Any, max_range: float, config: Any) -> tuple:
    """The ``key`` of :func:`likelihood_field_for`'s field (to cache fields by)."""
    s = config.scan
    return LikelihoodField.make_key(
        map.walls, map.bounds, float(max_range), s.resolution, None, s.sigma_hit, s.z_hit,
        s.z_rand, s.beam_exponent,
    )  # fmt: skip


def cached_field(
    map: Any,
    max_range: float,
    config: Any,
    field: LikelihoodField | None = None,
    cache: dict[Any, Any] | None = None,
) -> LikelihoodField:
    """MCL's field for ``map``, ``max_range`` [m] and ``config``: ``field`` when given (it must
    match, else ``ValueError``), else the one in ``cache`` under its content key, else a new
    one (stored in ``cache`` when given)."""
    key = ("mcl_field", field_key(map, max_range, config))
    if field is None and cache is not None:
        field = cache.get(key)
    if field is None:
        field = likelihood_field_for(map, max_range, config)
        if cache is not None:
            cache[key] = field
    elif key[1] != field.key:
        raise ValueError(
            "mcl: the prebuilt likelihood field does not match this map, the scanner's "
            "max_range or config.scan; build it with likelihood_field_for(map, "
            "max_range, config)"
        )
    return field

"""Unmapped static clutter: boxes and cylinders that stand in the world but not in the map.

``place_clutter(cfg, world_map, centre, rng, start_xy)`` draws a :class:`Clutter`: ``boxes``
``(K, 4, 2)`` (corners, counter-clockwise; rectangles at a random heading) and ``circles``
``(C, 3)`` ``[x, y, r]`` (bins, plant pots, a person-sized column). The world adds them to its
pymunk space (static, collision type of a wall) and the world's scanner sees them (boxes as
segments, :meth:`Clutter.segments`; cylinders through the circle caster of
:mod:`mobrob_gym.sensors.raycast_world`); the localiser's map does not have them.

Placement, one item after the other, by rejection (batches of 64, 256, 1024 and 1216
candidates, the boxes' outline test on the first eighth of a batch that pass the cheaper
tests; growing batches, because a batch costs mostly numpy's call overhead and where the first
fails the band beside the path is narrow, as in a corridor, and rejects most candidates;
candidate centres uniform in arc length along the path, on either side, ``path_clearance``
to ``path_clearance + 3`` m off it: where the scanner sees them): the item lies in the map's
free space at least ``wall_gap`` [m] from every wall (a box's outline sampled every 10 cm; no
wall end inside it), its nearest point at least ``path_clearance`` [m] from the centre line
(the path stays drivable), its circumscribed circle ``gap`` [m] clear of
the others' and ``start_clearance`` [m] clear of the robot's start. ``count`` is the most
items placed: where the free space off the path runs out (a narrow corridor) there are fewer
(``len(clutter)`` tells how many stand: an item that finds no place is left out);
``strict=True`` raises ``ValueError`` naming ``world.clutter.count`` instead.

The draws of a batch are numpy's; the tests run compiled, candidate after candidate in batch
order, up to the first that passes (:mod:`~mobrob_gym.world.clutter_kernels`: the same
comparisons on the same floats as the array tests they replaced, so the same items).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mobrob_gym.config import check_in_range, check_nonneg, check_positive
from mobrob_gym.world.clutter_kernels import first_box, first_cylinder
from mobrob_gym.world.map_index import IndexedFreeTest, SegmentGrid
from mobrob_gym.world.map_model import Map

__all__ = ["Clutter", "ClutterConfig", "place_clutter"]

# candidates per draw, growing (where the first draws fail, the band beside the path is
# narrow: a few large draws cost less than many small ones); 2560 in all per item [-]
_BATCHES = (64, 256, 1024, 1216)
_BOX_SHARE = 8  # one box candidate in this many of a draw gets the outline test [-]
_REACH = 3.0  # candidate centres lie up to this far beyond the path clearance [m]
_REACH_MARGIN = 0.01  # the distance grids reach this far beyond their thresholds [m]


def _check_range(name: str, value: object, unit: str) -> tuple[float, float]:
    if not hasattr(value, "__len__") or len(value) != 2:
        raise ValueError(f"{name} must be a (lo, hi) pair [{unit}], got {value!r}")
    lo = check_positive(f"{name}[0]", value[0], unit)
    hi = check_positive(f"{name}[1]", value[1], unit)
    if lo > hi:
        raise ValueError(f"{name} must have lo <= hi [{unit}], got {tuple(value)!r}")
    return lo, hi


@dataclass(frozen=True)
class ClutterConfig:
    """Unmapped static clutter (default: none, as in v0).

    Attributes:
        count: number of items [-].
        cylinder_fraction: share of items that are cylinders (the rest are boxes) [-].
        box_side: range of a box's side lengths [m], each side drawn uniformly.
        cylinder_radius: range of a cylinder's radius [m].
        path_clearance: least distance from the centre line to an item's nearest point [m].
        wall_gap: least distance from an item to a wall [m].
        gap: least gap between the circumscribed circles of two items [m].
        start_clearance: least distance from the robot's start to an item's centre [m].
    """

    count: int = 0  # [-]
    cylinder_fraction: float = 0.5  # [-]
    box_side: tuple[float, float] = (0.3, 0.6)  # [m]
    cylinder_radius: tuple[float, float] = (0.1, 0.25)  # [m]
    path_clearance: float = 0.6  # [m]
    wall_gap: float = 0.02  # [m]
    gap: float = 0.2  # [m]
    start_clearance: float = 1.0  # [m]

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or not isinstance(self.count, int | np.integer):
            raise ValueError(f"world.clutter.count must be an integer >= 0 [-], got {self.count!r}")
        if self.count < 0:
            raise ValueError(f"world.clutter.count must be >= 0 [-], got {self.count}")
        check_in_range("world.clutter.cylinder_fraction", self.cylinder_fraction, 0.0, 1.0)
        _check_range("world.clutter.box_side", self.box_side, "m")
        _check_range("world.clutter.cylinder_radius", self.cylinder_radius, "m")
        check_nonneg("world.clutter.path_clearance", self.path_clearance, "m")
        check_nonneg("world.clutter.wall_gap", self.wall_gap, "m")
        check_nonneg("world.clutter.gap", self.gap, "m")
        check_nonneg("world.clutter.start_clearance", self.start_clearance, "m")


@dataclass(frozen=True, eq=False)
class Clutter:
    """Placed clutter: ``boxes (K, 4, 2)`` corners [m], ``circles (C, 3)`` ``[x, y, r]`` [m]."""

    boxes: np.ndarray
    circles: np.ndarray

    @staticmethod
    def empty() -> Clutter:
        return Clutter(np.zeros((0, 4, 2)), np.zeros((0, 3)))

    def __len__(self) -> int:
        return self.boxes.shape[0] + self.circles.shape[0]

    def segments(self) -> np.ndarray:
        """The boxes' edges ``(4K, 4)`` ``[x1, y1, x2, y2]`` [m]."""
        b = self.boxes
        return np.concatenate((b, np.roll(b, -1, axis=1)), axis=2).reshape(-1, 4)

    def rings(self, sides: int = 16) -> list[np.ndarray]:
        """Outlines as rings: the boxes, and each cylinder as a circumscribed ``sides``-gon."""
        a = 2.0 * math.pi * (np.arange(sides) + 0.5) / sides
        grow = 1.0 / math.cos(math.pi / sides)
        circ = [
            np.column_stack((x + r * grow * np.cos(a), y + r * grow * np.sin(a)))
            for x, y, r in self.circles
        ]
        return [*self.boxes, *circ]


def _box_corners(c: np.ndarray, a: np.ndarray, b: np.ndarray, th: np.ndarray) -> np.ndarray:
    """Corners ``(K, 4, 2)`` of rectangles with centres ``c (K, 2)``, sides ``a, b``, heading."""
    u = np.stack((np.cos(th), np.sin(th)), axis=-1)
    v = np.stack((-u[:, 1], u[:, 0]), axis=-1)
    sx = np.array((-0.5, 0.5, 0.5, -0.5))
    sy = np.array((-0.5, -0.5, 0.5, 0.5))
    return (
        c[:, None, :]
        + (sx[None, :] * a[:, None])[..., None] * u[:, None, :]
        + (sy[None, :] * b[:, None])[..., None] * v[:, None, :]
    )


def _inside_boxes(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """``(K,)``: does any of ``points (P, 2)`` lie inside box ``k`` (convex, counter-clockwise)?
    The numpy reference of the compiled :func:`~.placement_kernels.boxes_containing`."""
    e = np.roll(corners, -1, axis=1) - corners  # (K, 4, 2)
    d = points[None, None, :, :] - corners[:, :, None, :]  # (K, 4, P, 2)
    cross = e[:, :, None, 0] * d[..., 1] - e[:, :, None, 1] * d[..., 0]
    return np.any(np.all(cross > 0.0, axis=1), axis=1)


def place_clutter(
    cfg: ClutterConfig,
    world_map: Map,
    centre: np.ndarray,
    rng: np.random.Generator,
    start_xy: np.ndarray | tuple[float, float] = (np.inf, np.inf),
    strict: bool = False,
) -> Clutter:
    """Draw ``cfg.count`` items (see the module docstring); ``centre`` ``(M, 2)`` [m] densely
    sampled centre line, ``start_xy`` the robot's start [m]."""
    if cfg.count == 0:
        return Clutter.empty()
    walls = np.asarray(world_map.walls, dtype=np.float64)
    ends = walls.reshape(-1, 2)
    # world_map.is_free, compiled and indexed; the distances to the path and the walls
    # through grids whose reach lies beyond every threshold they are compared with, so the
    # answers are the full scans' (mobrob_gym.world.map_index)
    is_free = IndexedFreeTest(world_map, reach=cfg.wall_gap)
    reach = max(cfg.cylinder_radius[1], 0.5 * cfg.box_side[1]) + _REACH_MARGIN
    to_path = SegmentGrid(_segs(centre), cfg.path_clearance + reach).tables
    to_walls = SegmentGrid(walls, cfg.wall_gap + reach).tables
    start = np.asarray(start_xy, dtype=np.float64).reshape(2)
    placed = np.zeros((0, 3))  # circumscribed circles
    boxes, circles = [], []
    kinds = rng.random(cfg.count) < cfg.cylinder_fraction
    line = _CentreLine(centre)
    k = math.ceil(cfg.box_side[1] / 0.1) + 1  # outline points per edge
    t = np.linspace(0.0, 1.0, k)
    tests = (start, float(cfg.start_clearance))
    free = is_free.tables
    out_c, out_corners = np.empty(2), np.empty((4, 2))
    for cyl in kinds:
        for n in _BATCHES:
            draws = line.draws(rng, cfg.path_clearance, n)
            # the first candidate of the batch that passes every test (compiled, in batch
            # order, each candidate's centre and corners made when it is tested:
            # mobrob_gym.world.clutter_kernels)
            if cyl:
                r = rng.uniform(*cfg.cylinder_radius, n)
                i = first_cylinder(
                    *draws, line.tables, r, *tests, placed, float(cfg.gap), to_path,
                    float(cfg.path_clearance), free, to_walls, float(cfg.wall_gap), out_c,
                )  # fmt: skip
                reach = r
            else:
                a = rng.uniform(*cfg.box_side, n)
                b = rng.uniform(*cfg.box_side, n)
                th = rng.uniform(0.0, 0.5 * math.pi, n)
                reach = 0.5 * np.hypot(a, b)
                i = first_box(
                    *draws, line.tables, a, b, np.cos(th), np.sin(th), reach, n // _BOX_SHARE,
                    *tests, placed, float(cfg.gap), to_path, float(cfg.path_clearance), free,
                    t, float(cfg.wall_gap), ends, out_c, out_corners,
                )  # fmt: skip
            if i >= 0:
                placed = np.vstack((placed, (out_c[0], out_c[1], reach[i])))
                if cyl:
                    circles.append((out_c[0], out_c[1], r[i]))
                else:
                    boxes.append(out_corners.copy())
                break
        else:
            if not strict:
                continue  # this one does not fit; a smaller next one may
            raise ValueError(
                f"world.clutter.count = {cfg.count}: only {len(boxes) + len(circles)} items fit "
                f"in map {world_map.name!r} at path_clearance {cfg.path_clearance} [m] and "
                f"gap {cfg.gap} [m]; lower world.clutter.count or the clearances"
            )
    return Clutter(np.array(boxes).reshape(-1, 4, 2), np.array(circles).reshape(-1, 3))


class _CentreLine:
    """The centre line's pieces as :meth:`beside` reads them, made once per
    :func:`place_clutter` call: the unit tangent and left normal of every piece (the
    candidates' arithmetic per piece, done once instead of once per candidate; the same
    floats)."""

    def __init__(self, centre: np.ndarray) -> None:
        seg = np.diff(centre, axis=0)
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self.centre = centre
        self.cum = np.concatenate(([0.0], np.cumsum(seg_len)))
        self.last = seg.shape[0] - 1
        self.tangent = seg / np.maximum(seg_len, 1e-12)[:, None]
        self.normal = np.column_stack((-self.tangent[:, 1], self.tangent[:, 0]))
        points = np.ascontiguousarray(centre, dtype=np.float64)
        self.tables = (points, self.cum, self.tangent, self.normal, self.last)  # the kernels'

    def draws(
        self, rng: np.random.Generator, clearance: float, n: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The draws of :meth:`beside` for ``n`` candidates: arc length [m], distance off the
        line [m] and the side (a uniform; < 0.5: left), in its order (the compiled placement
        makes each candidate's point from them, the floats of :meth:`beside`)."""
        s = rng.uniform(0.0, self.cum[-1], n)
        off = rng.uniform(clearance, clearance + _REACH, n)
        return s, off, rng.random(n)

    def beside(self, rng: np.random.Generator, clearance: float, n: int) -> np.ndarray:
        """``n`` candidate centres ``(n, 2)`` [m] beside the centre line: uniform in arc
        length, on either side, ``clearance`` to ``clearance + _REACH`` [m] off it."""
        cum = self.cum
        s = rng.uniform(0.0, cum[-1], n)
        off = rng.uniform(clearance, clearance + _REACH, n)
        off *= np.where(rng.random(n) < 0.5, 1.0, -1.0)
        k = np.searchsorted(cum, s, side="right")
        k -= 1
        np.minimum(np.maximum(k, 0, out=k), self.last, out=k)  # the clip into the pieces
        base = self.centre[k] + self.tangent[k] * (s - cum[k])[:, None]
        return base + off[:, None] * self.normal[k]


def _beside(
    centre: np.ndarray,
    seg: np.ndarray,
    seg_len: np.ndarray,
    cum: np.ndarray,
    rng: np.random.Generator,
    clearance: float,
    n: int,
) -> np.ndarray:
    """``n`` candidate centres ``(K, 2)`` [m] beside the centre line: uniform in arc
    length, on either side, ``clearance`` to ``clearance + _REACH`` [m] off it. The
    reference of :meth:`_CentreLine.beside` (the same draws and points)."""
    s = rng.uniform(0.0, cum[-1], n)
    off = rng.uniform(clearance, clearance + _REACH, n)
    off *= np.where(rng.random(n) < 0.5, 1.0, -1.0)
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, seg.shape[0] - 1)
    t = seg[k] / np.maximum(seg_len[k], 1e-12)[:, None]
    base = centre[k] + t * (s - cum[k])[:, None]
    return base + off[:, None] * np.column_stack((-t[:, 1], t[:, 0]))


def _segs(centre: np.ndarray) -> np.ndarray:
    return np.hstack((centre[:-1], centre[1:]))

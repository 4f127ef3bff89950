"""Ground friction field: a base friction coefficient plus low- (or high-) friction patches.

``Ground(mu=0.8, patches=(CirclePatch(2.0, 1.0, 0.5, mu=0.1),))``; ``ground.mu_at(x, y)`` is the
coefficient [-] at a point: the last patch that contains the point wins, else the base value.
The world asks it for every wheel's contact point each substep (a vehicle's wheels can stand on
different surfaces, e.g. one wheel on an ice patch); with no patches it is a constant.
:meth:`Ground.mu_at_wheels` answers that in one compiled pass over the patches (a realistic
floor has ten or so: puddles, dust, door thresholds), with the very comparisons of
:meth:`Ground.mu_at`, so the values are the same.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mobrob_gym.config import check_finite, check_nonneg, check_positive, from_mapping
from mobrob_gym.jit import inline_kernel, kernel

__all__ = ["CirclePatch", "Ground", "RectPatch"]


@dataclass(frozen=True)
class CirclePatch:
    """A disc of friction ``mu`` [-] centred at (``x``, ``y``) [m] with ``radius`` [m]."""

    x: float  # [m]
    y: float  # [m]
    radius: float  # [m]
    mu: float  # [-]

    def __post_init__(self) -> None:
        check_finite("patch.x", self.x, "m")
        check_finite("patch.y", self.y, "m")
        check_positive("patch.radius", self.radius, "m")
        check_nonneg("patch.mu", self.mu, "-")

    def contains(self, x: float, y: float) -> bool:
        """Whether the point (x, y) [m] is inside the disc (boundary included)."""
        dx = x - self.x
        dy = y - self.y
        return dx * dx + dy * dy <= self.radius * self.radius

    def contains_points(self, xy: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`contains` for points (M, 2) [m] -> bool (M,)."""
        d = xy - np.array([self.x, self.y])
        return np.einsum("ij,ij->i", d, d) <= self.radius * self.radius


@dataclass(frozen=True)
class RectPatch:
    """An axis-aligned rectangle [xmin, xmax] x [ymin, ymax] [m] of friction ``mu`` [-]."""

    xmin: float  # [m]
    ymin: float  # [m]
    xmax: float  # [m]
    ymax: float  # [m]
    mu: float  # [-]

    def __post_init__(self) -> None:
        for name in ("xmin", "ymin", "xmax", "ymax"):
            check_finite(f"patch.{name}", getattr(self, name), "m")
        if not (self.xmin < self.xmax and self.ymin < self.ymax):
            raise ValueError(
                "RectPatch needs xmin < xmax and ymin < ymax [m], got "
                f"x: [{self.xmin}, {self.xmax}], y: [{self.ymin}, {self.ymax}]"
            )
        check_nonneg("patch.mu", self.mu, "-")

    def contains(self, x: float, y: float) -> bool:
        """Whether the point (x, y) [m] is inside the rectangle (boundary included)."""
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax

    def contains_points(self, xy: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`contains` for points (M, 2) [m] -> bool (M,)."""
        x = xy[:, 0]
        y = xy[:, 1]
        return (x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)


Patch = CirclePatch | RectPatch


def _as_patch(p: object) -> Patch:
    """A patch from a patch, a mapping of its fields, or a plain sequence (e.g. from YAML):
    4 numbers ``(x, y, radius, mu)`` -> circle, 5 ``(xmin, ymin, xmax, ymax, mu)`` -> rect."""
    if isinstance(p, CirclePatch | RectPatch):
        return p
    if isinstance(p, Mapping):
        cls = CirclePatch if ("radius" in p or "x" in p) else RectPatch
        try:
            return from_mapping(cls, p, where="ground.patch")
        except TypeError as err:
            raise ValueError(f"ground patch {dict(p)!r}: {err}") from None
    if isinstance(p, Sequence) and not isinstance(p, str) and len(p) in (4, 5):
        return CirclePatch(*p) if len(p) == 4 else RectPatch(*p)
    raise ValueError(
        "ground.patches must hold CirclePatch/RectPatch objects, mappings of their fields, "
        f"(x, y, radius, mu) or (xmin, ymin, xmax, ymax, mu) sequences, got {p!r}"
    )


@dataclass(frozen=True)
class Ground:
    """Friction field of the floor.

    Attributes:
        mu: base Coulomb friction coefficient tyre/floor [-] (rubber on a dry indoor floor
            ~0.6-1.0, on a wet or dusty one ~0.3, on ice ~0.05-0.1).
        patches: regions with their own coefficient; later ones take precedence. Also
            accepted: mappings of a patch's fields, ``(x, y, radius, mu)`` (circle) or
            ``(xmin, ymin, xmax, ymax, mu)`` (rectangle) sequences.
    """

    mu: float = 0.8  # [-]
    patches: tuple[Patch, ...] = ()

    def __post_init__(self) -> None:
        check_nonneg("ground.mu", self.mu, "-")
        object.__setattr__(self, "patches", tuple(_as_patch(p) for p in self.patches))
        object.__setattr__(self, "_table", _patch_table(self.patches))

    @property
    def patch_table(self) -> np.ndarray:
        """The patches as rows ``[kind, a, b, c, d, mu]`` (kind 0 a circle ``(x, y, radius)``,
        kind 1 a rectangle ``(xmin, ymin, xmax, ymax)``; ``(0, 6)`` without patches): what the
        compiled look-ups (:func:`_mu_point`) read, read-only."""
        return self._table

    @property
    def uniform(self) -> bool:
        """True when the friction is the same everywhere (no patches)."""
        return not self.patches

    def mu_at(self, x: float, y: float) -> float:
        """Friction coefficient [-] at the point (x, y) [m]."""
        mu = self.mu
        for p in self.patches:
            if p.contains(x, y):
                mu = p.mu
        return mu

    def mu_at_wheels(self, points: list[tuple[float, float]]) -> np.ndarray:
        """:meth:`mu_at` for a few points (a vehicle's wheels, ``[(x, y), ...]`` [m]) in one
        compiled pass: coefficients ``(M,)`` [-], the same values."""
        xy = np.array(points, dtype=np.float64).reshape(-1, 2)
        out = np.empty(xy.shape[0])
        _mu_at(self._table, float(self.mu), xy, out)
        return out

    def mu_under(self, x: float, y: float, angle: float, offsets: np.ndarray) -> np.ndarray:
        """:meth:`mu_at` under points at body-frame ``offsets`` ``(M, 2)`` [m] of a body at
        ``(x, y)`` [m], heading ``angle`` [rad] (a vehicle's wheels: the arithmetic of
        ``Vehicle.wheel_positions``), in one compiled pass: ``(M,)`` [-]."""
        out = np.empty(offsets.shape[0])
        mu_under_points(self._table, float(self.mu), x, y, angle, offsets, out)
        return out

    def mu_at_points(self, xy: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`mu_at`: points (M, 2) [m] -> coefficients (M,) [-]."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        mu = np.full(len(xy), self.mu)
        for p in self.patches:
            mu[p.contains_points(xy)] = p.mu
        return mu


def _patch_table(patches: tuple[Patch, ...]) -> np.ndarray:
    """Rows ``[kind, a, b, c, d, mu]`` of the patches: kind 0 a circle ``(x, y, radius)``,
    kind 1 a rectangle ``(xmin, ymin, xmax, ymax)``."""
    rows = [
        (0.0, p.x, p.y, p.radius, 0.0, p.mu)
        if isinstance(p, CirclePatch)
        else (1.0, p.xmin, p.ymin, p.xmax, p.ymax, p.mu)
        for p in patches
    ]
    table = np.array(rows, dtype=np.float64).reshape(-1, 6)
    table.flags.writeable = False
    return table


@inline_kernel
def _mu_point(table, base, x, y):  # pragma: no cover - compiled
    """The friction at ``(x, y)``: the last patch of ``table`` (rows as in
    :func:`_patch_table`) that contains it, else ``base``; the comparisons of ``contains``."""
    mu = base
    for k in range(table.shape[0]):
        if table[k, 0] == 0.0:
            dx = x - table[k, 1]
            dy = y - table[k, 2]
            r = table[k, 3]
            if dx * dx + dy * dy <= r * r:
                mu = table[k, 5]
        elif table[k, 1] <= x <= table[k, 3] and table[k, 2] <= y <= table[k, 4]:
            mu = table[k, 5]
    return mu


@kernel
def _mu_at(table, base, xy, out):  # pragma: no cover - compiled
    """``out[i]``: the friction at ``xy[i]`` (:func:`_mu_point`)."""
    for i in range(xy.shape[0]):
        out[i] = _mu_point(table, base, xy[i, 0], xy[i, 1])


@kernel
def mu_under_points(table, base, x0, y0, angle, offsets, out):  # pragma: no cover - compiled
    """``out[i]``: the friction under body-frame point ``offsets[i]`` of a body at
    ``(x0, y0, angle)``, placed as ``Vehicle.wheel_positions`` places a wheel."""
    c = math.cos(angle)
    s = math.sin(angle)
    for i in range(offsets.shape[0]):
        rx = offsets[i, 0]
        ry = offsets[i, 1]
        out[i] = _mu_point(table, base, x0 + c * rx - s * ry, y0 + s * rx + c * ry)

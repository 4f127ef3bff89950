"""What one frame shows: the :class:`Scene` the env fills each frame, in world units.

Every array is converted to float64 and shape-checked on construction, so a wrong shape fails
where the scene is built, naming the field, instead of deep inside a pygame call. Optional parts
are ``None`` (not drawn). Nothing here imports pygame.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mobrob_gym.config import check_nonneg, check_positive

__all__ = ["Scene"]


def _array(name: str, value: Any, shape: tuple[int | None, ...], optional: bool) -> Any:
    """``value`` as a float64 array of ``shape`` (None = any length); None passes if optional."""
    if value is None:
        if optional:
            return None
        raise ValueError(f"Scene.{name} is required")
    arr = np.asarray(value, dtype=float)
    if arr.size == 0 and len(shape) == 2 and shape[0] is None:
        arr = arr.reshape(0, shape[1])
    ok = arr.ndim == len(shape) and all(
        s is None or s == n for s, n in zip(shape, arr.shape, strict=False)
    )
    if not ok:
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"Scene.{name} must have shape {want}, got {arr.shape}")
    return arr


@dataclasses.dataclass
class Scene:
    """Everything one frame draws, in the world frame ([m], [rad]).

    Static map parts (cached by the renderer while they and the view stay the same):

    - ``walls`` (W, 4) [m]: segments ``[x1, y1, x2, y2]``.
    - ``landmarks`` (L, 2) [m]: beacon positions.
    - ``path_points`` (M, 2) [m]: the densely sampled centre line; ``path_closed`` joins the
      last point to the first; ``corridor`` [m] is the half-width of the shaded band around it
      (0: no band).
    - ``path_vertices`` (V, 2) [m]: the path's break points (small marks).
    - ``map_walls`` (M, 4) [m]: the localiser's map where it differs from the world's
      ``walls`` (the map error: offset walls, moved furniture, a door shut in the map), drawn
      as thin lines over the world's walls.
    - ``clutter_boxes`` (K, 4, 2) [m] corners and ``clutter_circles`` (C, 3) ``[x, y, r]``
      [m]: objects in the world but not in the map (hatched, in another colour than walls).
    - ``patch_circles`` (Q, 4) ``[x, y, r, mu]`` and ``patch_rects`` (R, 5) ``[xmin, ymin,
      xmax, ymax, mu]`` [m, -]: floor patches of friction ``mu``, tinted the stronger the
      more slippery they are than ``floor_mu`` [-] (wet or dusty floor, door thresholds, ice).

    Moving parts:

    - ``robot_pose`` (3,) true pose; the body is a ``robot_length`` x ``robot_width`` [m]
      rectangle whose centre sits ``robot_body_offset`` [m] ahead of the pose along the heading;
      ``wheels`` are ``(x, y, angle, length, width)`` in [m, m, rad, m, m], world frame, as a
      list of 5-tuples or a (K, 5) array.
    - ``estimate_pose`` (3,) and ``estimate_cov`` (3, 3) [m^2, rad^2]: the localiser's belief,
      drawn as the 95 % position ellipse and a heading arrow with its +-2 sigma wedge.
    - ``particles`` (N, 3) with optional ``particle_weights`` (N,) (dots, opacity by weight).
    - ``people`` (P, 3) ``[x, y, r]`` [m] with optional ``people_velocities`` (P, 2) [m/s]:
      pedestrians, filled discs with a velocity arrow (the distance walked in 0.5 s).
    - ``scan_pose`` (3,), ``scan_ranges`` (B,) [m], ``scan_angles`` (B,) [rad, scanner frame],
      ``scan_max_range`` [m]: beams from the scanner origin; a range >= max_range (or not
      finite) is a miss, drawn to max_range in another colour; ``scan_dropped`` (B,) bool
      marks the dropped beams (drawn faint, dashed, with an x at max range).
    - ``ghost_pose`` (3,), ``ghost_cov`` (3, 3) [m^2, rad^2] and ``ghost_trail`` (T, 2) [m]: a
      second belief drawn beside the first, as a hollow outline of the robot's body with its
      95 % ellipse (teleoperation: dead reckoning on the same readings as MCL), named
      ``ghost_label`` in the colour key.
    - ``target`` (2,) [m]: look-ahead / carrot point; ``gps`` (2,) [m]: the latest GPS fix.
    - ``true_trail`` / ``estimate_trail`` (T, 2) [m]: past positions.
    - ``text``: label -> value strings for the panel (time, speed, errors, ESS ...).
    """

    walls: Any = None
    landmarks: Any = None
    path_points: Any = None
    path_closed: bool = False
    corridor: float = 0.0  # [m] half-width of the corridor band
    path_vertices: Any = None
    map_walls: Any = None
    clutter_boxes: Any = None
    clutter_circles: Any = None
    patch_circles: Any = None
    patch_rects: Any = None
    floor_mu: float = 0.8  # [-] friction of the floor outside the patches
    robot_pose: Any = None
    robot_length: float = 0.4  # [m]
    robot_width: float = 0.3  # [m]
    robot_body_offset: float = 0.0  # [m] body centre ahead of the pose
    wheels: Any = None
    estimate_pose: Any = None
    estimate_cov: Any = None
    particles: Any = None
    particle_weights: Any = None
    people: Any = None
    people_velocities: Any = None
    scan_pose: Any = None
    scan_ranges: Any = None
    scan_angles: Any = None
    scan_max_range: float = 0.0  # [m]
    scan_dropped: Any = None
    ghost_pose: Any = None
    ghost_cov: Any = None
    ghost_trail: Any = None
    ghost_label: str = "dead reckoning"
    target: Any = None
    gps: Any = None
    true_trail: Any = None
    estimate_trail: Any = None
    text: Mapping[str, str] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        opt = True
        self.walls = _array("walls", self.walls if self.walls is not None else [], (None, 4), opt)
        lm = self.landmarks if self.landmarks is not None else []
        self.landmarks = _array("landmarks", lm, (None, 2), opt)
        self.path_points = _array("path_points", self.path_points, (None, 2), opt)
        self.path_vertices = _array("path_vertices", self.path_vertices, (None, 2), opt)
        self.corridor = check_nonneg("Scene.corridor", self.corridor, "m")
        self.map_walls = _array("map_walls", self.map_walls, (None, 4), opt)
        self.clutter_boxes = _array("clutter_boxes", self.clutter_boxes, (None, 4, 2), opt)
        self.clutter_circles = _array("clutter_circles", self.clutter_circles, (None, 3), opt)
        self.patch_circles = _array("patch_circles", self.patch_circles, (None, 4), opt)
        self.patch_rects = _array("patch_rects", self.patch_rects, (None, 5), opt)
        self.floor_mu = check_positive("Scene.floor_mu", self.floor_mu, "-")
        self.people = _array("people", self.people, (None, 3), opt)
        self.people_velocities = _array("people_velocities", self.people_velocities, (None, 2), opt)
        if self.people_velocities is not None and (
            self.people is None or len(self.people_velocities) != len(self.people)
        ):
            raise ValueError("Scene.people_velocities needs one (vx, vy) [m/s] per person")
        self.robot_pose = _array("robot_pose", self.robot_pose, (3,), opt)
        self.robot_length = check_positive("Scene.robot_length", self.robot_length, "m")
        self.robot_width = check_positive("Scene.robot_width", self.robot_width, "m")
        self.wheels = _array("wheels", self.wheels, (None, 5), opt)
        self.estimate_pose = _array("estimate_pose", self.estimate_pose, (3,), opt)
        self.estimate_cov = _array("estimate_cov", self.estimate_cov, (3, 3), opt)
        self.particles = _array("particles", self.particles, (None, 3), opt)
        self.particle_weights = _array("particle_weights", self.particle_weights, (None,), opt)
        if self.particle_weights is not None and (
            self.particles is None or len(self.particle_weights) != len(self.particles)
        ):
            n = None if self.particles is None else len(self.particles)
            raise ValueError(
                f"Scene.particle_weights has {len(self.particle_weights)} entries but there "
                f"are {n} particles; pass one weight per particle (or None)"
            )
        self.scan_pose = _array("scan_pose", self.scan_pose, (3,), opt)
        self.scan_ranges = _array("scan_ranges", self.scan_ranges, (None,), opt)
        self.scan_angles = _array("scan_angles", self.scan_angles, (None,), opt)
        if self.scan_ranges is not None:
            if self.scan_pose is None or self.scan_angles is None:
                raise ValueError("Scene.scan_ranges needs scan_pose and scan_angles too")
            if self.scan_angles.shape != self.scan_ranges.shape:
                raise ValueError(
                    f"Scene.scan_angles has shape {self.scan_angles.shape} but scan_ranges "
                    f"has {self.scan_ranges.shape}; give one angle per beam"
                )
            self.scan_max_range = check_positive("Scene.scan_max_range", self.scan_max_range, "m")
        if self.scan_dropped is not None:
            self.scan_dropped = np.asarray(self.scan_dropped, dtype=bool)
            if self.scan_ranges is None or self.scan_dropped.shape != self.scan_ranges.shape:
                raise ValueError(
                    f"Scene.scan_dropped has shape {self.scan_dropped.shape}; it needs "
                    "scan_ranges and one flag per beam"
                )
        self.ghost_pose = _array("ghost_pose", self.ghost_pose, (3,), opt)
        self.ghost_cov = _array("ghost_cov", self.ghost_cov, (3, 3), opt)
        self.ghost_trail = _array("ghost_trail", self.ghost_trail, (None, 2), opt)
        self.target = _array("target", self.target, (2,), opt)
        self.gps = _array("gps", self.gps, (2,), opt)
        self.true_trail = _array("true_trail", self.true_trail, (None, 2), opt)
        self.estimate_trail = _array("estimate_trail", self.estimate_trail, (None, 2), opt)
        if not isinstance(self.text, Mapping):
            raise ValueError(f"Scene.text must be a mapping label -> str, got {self.text!r}")

    def static_key(self) -> int:
        """A hash of the static map parts; the renderer redraws its background when it changes."""
        parts: Sequence[Any] = (
            self.walls,
            self.landmarks,
            self.path_points,
            self.path_vertices,
            self.map_walls,
            self.clutter_boxes,
            self.clutter_circles,
            self.patch_circles,
            self.patch_rects,
        )
        blob = b"|".join(b"-" if p is None else p.tobytes() + str(p.shape).encode() for p in parts)
        return hash((blob, self.path_closed, self.corridor, self.floor_mu))

    def extent(self) -> tuple[float, float, float, float] | None:
        """World bounds (xmin, ymin, xmax, ymax) [m] of the static parts, or None if empty."""
        pts = [self.walls[:, :2], self.walls[:, 2:], self.landmarks]
        if self.path_points is not None:
            pad = self.corridor
            pts += [self.path_points - pad, self.path_points + pad]
        if self.path_vertices is not None:
            pts.append(self.path_vertices)
        allp = np.concatenate(pts, axis=0)
        allp = allp[np.isfinite(allp).all(axis=1)]
        if len(allp) == 0:
            return None
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

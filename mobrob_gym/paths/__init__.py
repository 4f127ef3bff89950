"""Path geometry: line, arc and spline segments, projection, named and random tracks.

The public API (see docs/ARCHITECTURE.md, "paths"):

- :class:`Path` and its segments :class:`LineSegment`, :class:`ArcSegment`,
  :class:`SplineSegment`: arc-length geometry (``point_at``, ``heading_at``,
  ``curvature_at``, ``pose_at``), ``project(points, s_hint=None)`` (exact for lines and arcs,
  micrometre-accurate for splines; windowed around a hint), ``sample(ds)``, ``vertices``,
  ``next_vertex_index``, ``segment_index_at``;
- builders from waypoints: :func:`polyline_path`, :func:`fillet_path` (corners rounded by
  tangent arcs), :func:`spline_path`, and :func:`chain_path` (turtle pieces);
- named tracks: :func:`make_track`, :data:`TRACK_NAMES` (all start at the origin heading +x);
- seeded random tracks: :func:`random_track` (smooth, curvature-limited) and
  :func:`random_polyline_track` (sharp corners);
- specs and files: :func:`path_from_spec`, :func:`save_track`, :func:`load_track`.
"""

from mobrob_gym.paths.builders import (
    chain_path,
    fillet_path,
    max_fillet_radii,
    polyline_path,
    spline_path,
)
from mobrob_gym.paths.path import Path, Segment
from mobrob_gym.paths.random_tracks import random_polyline_track, random_track
from mobrob_gym.paths.segments import ArcSegment, LineSegment
from mobrob_gym.paths.spec import TRACK_KINDS, load_track, path_from_spec, save_track
from mobrob_gym.paths.spline import SplineSegment
from mobrob_gym.paths.tracks import TRACK_NAMES, make_track

__all__ = [
    "TRACK_KINDS",
    "TRACK_NAMES",
    "ArcSegment",
    "LineSegment",
    "Path",
    "Segment",
    "SplineSegment",
    "chain_path",
    "fillet_path",
    "load_track",
    "make_track",
    "max_fillet_radii",
    "path_from_spec",
    "polyline_path",
    "random_polyline_track",
    "random_track",
    "save_track",
    "spline_path",
]

"""Tracks from plain descriptions (dicts, YAML/JSON files): ``path_from_spec``, save and load.

A track spec is one of:

- a string: a named track (``make_track(name)``);
- ``{"name": "circle", "scale": 1.0, "corridor": 0.5}``: a named track;
- ``{"waypoints": [[x, y], ...], "kind": "polyline" | "arcs" | "spline", "corridor": 0.5,
  "closed": false, "radius": r, "start_heading": h0, "end_heading": h1}`` [m, rad]:
  ``radius`` is required for ``arcs`` (each corner filleted with an arc of that radius),
  the headings are optional for open ``spline`` tracks; ``kind`` defaults to ``polyline``;
- ``{"segments": [...], "closed": false, "corridor": 0.5}``: explicit segments, each
  ``{"type": "line", "start": [x, y], "end": [x, y]}``,
  ``{"type": "arc", "center": [x, y], "radius": r, "start_angle": a, "sweep": phi}`` or
  ``{"type": "spline", "waypoints": [...], "closed": false}`` (what ``Path.to_spec`` writes
  for paths that were not built from one of the other forms, e.g. random tracks);
- a :class:`Path` (returned as it is).

Every error names the field (and the index inside a list) and what would be valid.
"""

from __future__ import annotations

import json
import pathlib
from collections.abc import Mapping
from numbers import Real
from typing import Any

import numpy as np
import yaml

from mobrob_gym.config import closest_key_hint
from mobrob_gym.paths.builders import fillet_path, polyline_path, spline_path
from mobrob_gym.paths.path import Path, Segment
from mobrob_gym.paths.segments import ArcSegment, LineSegment
from mobrob_gym.paths.spline import SplineSegment
from mobrob_gym.paths.tracks import make_track

__all__ = ["TRACK_KINDS", "load_track", "path_from_spec", "save_track"]

TRACK_KINDS = ("polyline", "arcs", "spline")
_FORMS = {
    "name": ("name", "scale", "corridor"),
    "waypoints": (
        "waypoints",
        "kind",
        "corridor",
        "closed",
        "radius",
        "start_heading",
        "end_heading",
    ),
    "segments": ("segments", "closed", "corridor"),
}
_SEGMENT_FIELDS = {
    "line": ("type", "start", "end"),
    "arc": ("type", "center", "radius", "start_angle", "sweep"),
    "spline": ("type", "waypoints", "closed", "start_heading", "end_heading", "ds"),
}


def _is_number(v: Any) -> bool:
    return isinstance(v, Real | np.integer | np.floating) and not isinstance(v, bool | np.bool_)


def _check_keys(spec: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in spec:
        if key not in allowed:
            raise ValueError(
                f"{where}: unknown field {key!r}" + closest_key_hint(str(key), allowed)
            )


def _number(
    spec: Mapping[str, Any],
    key: str,
    where: str,
    unit: str,
    default: Any = ...,
    low: float | None = None,
    strict: bool = False,
) -> Any:
    if key not in spec:
        if default is ...:
            raise ValueError(f"{where}: missing field {key!r} [{unit}]")
        return default
    v = spec[key]
    if not _is_number(v) or not np.isfinite(float(v)):
        raise ValueError(f"{where}: field {key!r} must be a finite number [{unit}], got {v!r}")
    v = float(v)
    if low is not None and (v <= low if strict else v < low):
        op = ">" if strict else ">="
        raise ValueError(f"{where}: field {key!r} must be {op} {low} [{unit}], got {v!r}")
    return v


def _bool(spec: Mapping[str, Any], key: str, where: str) -> bool:
    v = spec.get(key, False)
    if not isinstance(v, bool | np.bool_):
        raise ValueError(f"{where}: field {key!r} must be true or false, got {v!r}")
    return bool(v)


def _pair(spec: Mapping[str, Any], key: str, where: str) -> list[float]:
    if key not in spec:
        raise ValueError(f"{where}: missing field {key!r} ([x, y] [m])")
    v = spec[key]
    if (
        isinstance(v, str | bytes)
        or not hasattr(v, "__len__")
        or len(v) != 2
        or not all(_is_number(c) and np.isfinite(float(c)) for c in v)
    ):
        raise ValueError(
            f"{where}: field {key!r} must be a pair of finite numbers [x, y] [m], got {v!r}"
        )
    return [float(v[0]), float(v[1])]


def _segment(spec: Any, where: str) -> Segment:
    if not isinstance(spec, Mapping):
        raise ValueError(f"{where} must be a mapping with a 'type' field, got {spec!r}")
    kind = spec.get("type")
    if kind not in _SEGMENT_FIELDS:
        raise ValueError(
            f"{where}: field 'type' must be one of {sorted(_SEGMENT_FIELDS)}, "
            f"got {kind!r}" + closest_key_hint(str(kind), _SEGMENT_FIELDS)
        )
    _check_keys(spec, _SEGMENT_FIELDS[kind], where)
    try:
        if kind == "line":
            return LineSegment(_pair(spec, "start", where), _pair(spec, "end", where))
        if kind == "arc":
            return ArcSegment(
                _pair(spec, "center", where),
                _number(spec, "radius", where, "m", low=0.0, strict=True),
                _number(spec, "start_angle", where, "rad"),
                _number(spec, "sweep", where, "rad"),
            )
        if "waypoints" not in spec:
            raise ValueError(f"{where}: missing field 'waypoints'")
        return SplineSegment(
            spec["waypoints"],
            closed=_bool(spec, "closed", where),
            start_heading=_number(spec, "start_heading", where, "rad", None),
            end_heading=_number(spec, "end_heading", where, "rad", None),
            ds=_number(spec, "ds", where, "m", 0.05, low=0.0, strict=True),
        )
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def path_from_spec(spec: Any) -> Path:
    """Build a :class:`Path` from a track spec (see the module docstring)."""
    if isinstance(spec, Path):
        return spec
    if isinstance(spec, str):
        return make_track(spec)
    where = "track spec"
    if not isinstance(spec, Mapping):
        raise ValueError(
            f"{where} must be a track name, a mapping or a Path, got "
            f"{type(spec).__name__}: {spec!r}"
        )
    forms = [f for f in _FORMS if f in spec]
    if len(forms) != 1:
        what = "has none" if not forms else f"has {forms}"
        raise ValueError(
            f"{where} needs exactly one of the fields 'name', 'waypoints' or "
            f"'segments'; it {what} (fields given: {sorted(map(str, spec))})"
        )
    form = forms[0]
    _check_keys(spec, _FORMS[form], where)
    corridor = _number(spec, "corridor", where, "m", 0.5, low=0.0)
    if form == "name":
        name = spec["name"]
        if not isinstance(name, str):
            raise ValueError(f"{where}: field 'name' must be a string, got {name!r}")
        return make_track(
            name,
            scale=_number(spec, "scale", where, "-", 1.0, low=0.0, strict=True),
            corridor=corridor,
        )
    closed = _bool(spec, "closed", where)
    if form == "segments":
        segs = spec["segments"]
        if isinstance(segs, str | bytes | Mapping) or not hasattr(segs, "__len__") or not segs:
            raise ValueError(f"{where}: field 'segments' must be a non-empty list, got {segs!r}")
        built = [_segment(s, f"{where} field 'segments'[{i}]") for i, s in enumerate(segs)]
        return Path(built, closed=closed, corridor=corridor)
    kind = spec.get("kind", "polyline")
    if kind not in TRACK_KINDS:
        raise ValueError(
            f"{where}: unknown kind {kind!r}" + closest_key_hint(str(kind), TRACK_KINDS)
        )
    wp = spec["waypoints"]
    where_wp = f"{where} field 'waypoints'"
    try:
        if kind == "arcs":
            if "radius" not in spec:
                raise ValueError(f"{where}: missing field 'radius' [m] (needed for kind 'arcs')")
            r = _number(spec, "radius", where, "m", low=0.0, strict=True)
            return fillet_path(wp, r, closed=closed, corridor=corridor)
        for key in ("radius", "start_heading", "end_heading"):
            if key in spec and (kind == "polyline" or key == "radius"):
                raise ValueError(f"{where}: field {key!r} does not apply to kind {kind!r}")
        if kind == "spline":
            return spline_path(
                wp,
                closed=closed,
                corridor=corridor,
                start_heading=_number(spec, "start_heading", where, "rad", None),
                end_heading=_number(spec, "end_heading", where, "rad", None),
            )
        return polyline_path(wp, closed=closed, corridor=corridor)
    except ValueError as exc:
        msg = str(exc)
        if msg.startswith(("waypoints", "SplineSegment waypoints")):
            msg = where_wp + msg.split("waypoints", 1)[1]
        elif not msg.startswith(where):
            msg = f"{where}: {msg}"
        raise ValueError(msg) from None


def _format(file: pathlib.Path) -> str:
    suffix = file.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return "yaml"
    if suffix == ".json":
        return "json"
    raise ValueError(f"{file}: track files must end in .yaml, .yml or .json, got {suffix!r}")


def save_track(track: Any, file: str | pathlib.Path) -> pathlib.Path:
    """Write ``track`` (a Path or any track spec) to ``file`` (.yaml/.yml or .json) as its
    validated spec; returns the file path. ``load_track`` rebuilds the same path."""
    file = pathlib.Path(file)
    fmt = _format(file)
    spec = path_from_spec(track).to_spec()
    file.parent.mkdir(parents=True, exist_ok=True)
    with file.open("w") as fh:
        if fmt == "json":
            json.dump(spec, fh, indent=1)
            fh.write("\n")
        else:
            yaml.safe_dump(spec, fh, sort_keys=False, default_flow_style=None)
    return file


def load_track(file: str | pathlib.Path) -> Path:
    """Read a track spec from a YAML or JSON file and build it; errors name the file and the
    field."""
    file = pathlib.Path(file)
    fmt = _format(file)
    if not file.is_file():
        raise FileNotFoundError(f"track file not found: {file} (check the path)")
    text = file.read_text()
    try:
        data = json.loads(text) if fmt == "json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"{file}: not valid {fmt.upper()}: {exc}") from None
    if not isinstance(data, Mapping | str):
        raise ValueError(
            f"{file}: expected a track spec mapping at the top level, got {type(data).__name__}"
        )
    try:
        return path_from_spec(data)
    except ValueError as exc:
        raise ValueError(f"{file}: {exc}") from None

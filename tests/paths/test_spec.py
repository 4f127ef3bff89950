"""Track specs and files: every form, round trips, and every bad input's message."""

from __future__ import annotations

import json
import math
from pathlib import Path as FilePath

import numpy as np
import pytest
import yaml

from mobrob_gym.paths import (
    TRACK_NAMES,
    load_track,
    make_track,
    path_from_spec,
    random_polyline_track,
    random_track,
    save_track,
)

REPO = FilePath(__file__).resolve().parents[2]
WP = [[0, 0], [3, 0], [4, 2], [2, 4]]


def _same(a, b) -> None:
    assert a.length == pytest.approx(b.length, abs=1e-12)
    assert a.closed == b.closed and a.corridor == b.corridor
    s = np.linspace(0, a.length, 101)
    assert np.allclose(a.point_at(s), b.point_at(s), atol=1e-12)


@pytest.mark.parametrize("kind", ["polyline", "arcs", "spline"])
@pytest.mark.parametrize("closed", [False, True])
def test_waypoint_specs(kind: str, closed: bool) -> None:
    spec = {"waypoints": WP, "kind": kind, "corridor": 0.7, "closed": closed}
    if kind == "arcs":
        spec["radius"] = 0.5
    p = path_from_spec(spec)
    assert p.closed == closed and p.corridor == 0.7
    if kind != "arcs":
        assert np.allclose(p.vertices[: len(WP)], WP, atol=1e-9)
    _same(p, path_from_spec(p.to_spec()))


def test_name_forms_and_paths() -> None:
    _same(path_from_spec("circle"), make_track("circle"))
    _same(
        path_from_spec({"name": "hairpin", "scale": 2.0, "corridor": 0.2}),
        make_track("hairpin", scale=2.0, corridor=0.2),
    )
    p = make_track("square")
    assert path_from_spec(p) is p
    assert path_from_spec({"waypoints": WP}).to_spec()["kind"] == "polyline"  # default kind


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
def test_save_load_round_trip(tmp_path: FilePath, suffix: str) -> None:
    rng = np.random.default_rng(4)
    tracks = [make_track(n) for n in TRACK_NAMES] + [
        random_track(rng, length=15.0),
        random_polyline_track(rng, length=15.0),
        path_from_spec({"waypoints": WP, "kind": "spline", "start_heading": 0.5}),
    ]
    for i, t in enumerate(tracks):
        f = save_track(t, tmp_path / f"t{i}{suffix}")
        _same(load_track(f), t)
    f = save_track({"waypoints": WP, "kind": "arcs", "radius": 0.4}, tmp_path / f"w{suffix}")
    assert load_track(f).to_spec()["radius"] == 0.4


def test_example_track_file_loads() -> None:
    files = sorted((REPO / "configs" / "tracks").glob("*.yaml"))
    assert files
    for f in files:
        p = load_track(f)
        assert p.length > 0


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"waypoints": [[0, 0]]}, "at least 2 waypoints"),
        ({"waypoints": [[0, 0], [1, 0], [1, 0]]}, r"'waypoints'\[2\] repeats"),
        ({"waypoints": [[0, 0], [1, float("nan")]]}, r"'waypoints'\[1\] is not finite"),
        ({"waypoints": [[0, 0], [1, float("inf")]], "kind": "spline"}, r"\[1\] is not finite"),
        (
            {"waypoints": [[0, 0], [1, 0], [1, 1]], "kind": "arcs", "radius": 5.0},
            r"waypoints\[1\].*largest radius that fits there is 1 m",
        ),
        ({"waypoints": WP, "corridor": -0.1}, r"'corridor' must be >= 0.0 \[m\]"),
        ({"waypoints": WP, "kind": "splin"}, "unknown kind 'splin'; did you mean 'spline'"),
        ({"waypoints": WP, "kind": "arcs"}, "missing field 'radius'"),
        ({"waypoints": WP, "kind": "arcs", "radius": "big"}, "'radius' must be a finite number"),
        ({"waypoints": WP, "closed": "yes"}, "'closed' must be true or false"),
        ({"waypoints": WP, "radius": 1.0}, "'radius' does not apply"),
        ({"waypoints": "abc"}, "list of"),
        ({"waypoints": [[0, 0], [1, "x"]]}, r"'waypoints'\[1\] must be a pair"),
        ({"waypoints": WP, "corridr": 0.5}, "unknown field 'corridr'; did you mean 'corridor'"),
        ({"kind": "spline"}, "exactly one of"),
        ({"name": "circle", "waypoints": WP}, "exactly one of"),
        ({"name": "cirle"}, "did you mean 'circle'"),
        ({"name": 3}, "'name' must be a string"),
        ({"segments": []}, "non-empty list"),
        (
            {"segments": [{"type": "line", "start": [0, 0]}]},
            r"'segments'\[0\]: missing field 'end'",
        ),
        (
            {
                "segments": [
                    {
                        "type": "arc",
                        "center": [0, 0],
                        "radius": 1,
                        "start_angle": 0,
                        "sweep": 1,
                        "colour": 1,
                    }
                ]
            },
            "unknown field 'colour'",
        ),
        ({"segments": [{"type": "curve"}]}, "'type' must be one of"),
        (42, "must be a track name, a mapping or a Path"),
    ],
)
def test_bad_specs(spec, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        path_from_spec(spec)


def test_bad_files(tmp_path: FilePath) -> None:
    f = tmp_path / "t.yaml"
    f.write_text(yaml.safe_dump({"waypoints": [[0, 0], [1, 0]], "kind": "arcs"}))
    with pytest.raises(ValueError, match=r"t\.yaml: track spec: missing field 'radius'"):
        load_track(f)
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="top level"):
        load_track(f)
    f.write_text("waypoints: [[0, 0], [1, 0]\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_track(f)
    j = tmp_path / "t.json"
    j.write_text(json.dumps({"waypoints": [[0, 0], [0, 0]]}))
    with pytest.raises(ValueError, match=r"t\.json: .*'waypoints'\[1\] repeats"):
        load_track(j)
    with pytest.raises(FileNotFoundError):
        load_track(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match=r"\.yaml, \.yml or \.json"):
        save_track("circle", tmp_path / "t.txt")


def test_yaml_is_readable(tmp_path: FilePath) -> None:
    f = save_track(
        {"waypoints": WP, "kind": "arcs", "radius": 0.5, "closed": True}, tmp_path / "r.yaml"
    )
    data = yaml.safe_load(f.read_text())
    assert data == {
        "kind": "arcs",
        "waypoints": [[float(x), float(y)] for x, y in WP],
        "radius": 0.5,
        "closed": True,
        "corridor": 0.5,
    }
    assert math.isclose(load_track(f).length, path_from_spec(data).length)

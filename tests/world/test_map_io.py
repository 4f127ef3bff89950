"""Map files: YAML/JSON round trip, the example file, and field-naming errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from mobrob_gym.paths import make_track
from mobrob_gym.world.map_io import load_map, map_from_dict, map_to_dict, save_map
from mobrob_gym.world.maps import make_map

EXAMPLE = Path(__file__).resolve().parents[2] / "configs" / "maps" / "square_room.yaml"


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
@pytest.mark.parametrize("kind", ["corridor", "rooms"])
def test_round_trip(tmp_path, suffix, kind):
    m = make_map(kind, make_track("figure_eight"), np.random.default_rng(0))
    back = load_map(save_map(m, tmp_path / f"m{suffix}"))
    assert back.name == m.name and back.bounds == m.bounds
    assert np.array_equal(back.walls, m.walls) and np.array_equal(back.landmarks, m.landmarks)
    assert len(back.region) == len(m.region)
    assert all(np.array_equal(a, b) for a, b in zip(back.region, m.region, strict=True))
    pts = np.random.default_rng(1).uniform(-6, 6, (300, 2))
    assert np.array_equal(back.is_free(pts, 0.2), m.is_free(pts, 0.2))


def test_example_map_loads():
    m = load_map(EXAMPLE)
    assert m.name == "square_room" and m.walls.shape == (12, 4) and m.landmarks.shape == (4, 2)
    assert m.is_free(np.array([[0.0, 0.0]])).all()
    assert not m.is_free(np.array([[-1.5, 1.0], [1.5, -1.0]])).any()  # inside the pillars


def _good() -> dict:
    return map_to_dict(load_map(EXAMPLE))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("walls"), "missing map field 'walls'"),
        (lambda d: d.pop("bounds"), "missing map field 'bounds'"),
        (lambda d: d["walls"].__setitem__(3, [0.0, 1.0, 2.0]), r"walls\[3\] must be a list of 4"),
        (lambda d: d["walls"][5].__setitem__(1, "1e6"), r"walls\[5\] must hold numbers"),
        (lambda d: d["walls"].__setitem__(7, [1.0, 1.0, 1.0, 1.0]), r"walls\[7\] has zero length"),
        (lambda d: d.__setitem__("walls", "none"), "walls must be a list"),
        (lambda d: d["landmarks"].__setitem__(2, [1.0]), r"landmarks\[2\] must be a list of 2"),
        (lambda d: d.__setitem__("bounds", [3.0, -3.0, -3.0, 3.0]), "xmin < xmax"),
        (lambda d: d.__setitem__("bounds", [0, 0, 1]), "bounds must be a list of 4"),
        (lambda d: d.__setitem__("name", 3), "name must be a string"),
        (lambda d: d["region"][1].__setitem__(0, [0.0, None]), r"region\[1\]\[0\]"),
        (lambda d: d.__setitem__("wals", []), "unknown map field 'wals'; did you mean 'walls'"),
    ],
)
def test_bad_fields_are_named(tmp_path, edit, message):
    data = _good()
    edit(data)
    with pytest.raises(ValueError, match=message):
        map_from_dict(data)
    file = tmp_path / "bad.yaml"
    file.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=message):
        load_map(file)


def test_non_finite_json_and_bad_suffix(tmp_path):
    data = _good()
    data["walls"][0][2] = float("nan")
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(data))  # writes NaN, which json.loads reads back
    with pytest.raises(ValueError, match=r"walls\[0\] must be finite"):
        load_map(file)
    with pytest.raises(ValueError, match=r"\.yaml, \.yml or \.json"):
        save_map(load_map(EXAMPLE), tmp_path / "m.txt")
    with pytest.raises(FileNotFoundError, match="map file not found"):
        load_map(tmp_path / "nope.yaml")

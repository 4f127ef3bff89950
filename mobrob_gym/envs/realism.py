"""The env's realism levels and versions as nested config overrides, applied under the user's.

``realism="ideal" | "realistic" | "harsh"`` (an env kwarg and :class:`EnvConfig` field) names a
preset: a nested mapping of config overrides composed from the sensors' parameter sets
(:data:`~mobrob_gym.sensors.realism.SENSOR_REALISM`), the world's
(:data:`~mobrob_gym.world.realism.REALISM_PRESETS`: people, unmapped clutter, a map error,
floor patches) and the localisers' (:data:`~mobrob_gym.localisation.realism.LOCALISER_REALISM`,
with a per-vehicle part: :func:`~mobrob_gym.localisation.realism.localiser_realism`).
``ideal`` overrides nothing: the v0 world.

``version`` (0 or 1; the ids ``-v0`` and ``-v1`` register it) adds the version's defaults
(:data:`VERSION_DEFAULTS`): v1 defaults to ``realistic`` and observes the stall clock, the
scan (held between scans) and the measured steering angle.

:func:`compose` layers them: version defaults, then the realism preset, then the user's config
file and keyword arguments on top (a deep merge along the dataclass fields, so
``sensors={"scanner": {"n_beams": 32}}`` on v1 keeps the rest of the realistic scanner). The
merged mapping is then built and validated by :func:`~mobrob_gym.config.from_mapping`, whose
errors name the full key (``world.people.count must be >= 0``).
"""

from __future__ import annotations

import copy
import dataclasses
import typing
from collections.abc import Mapping
from typing import Any

from mobrob_gym.config import check_choice, check_int, to_dict
from mobrob_gym.localisation.realism import localiser_realism
from mobrob_gym.sensors.realism import SENSOR_REALISM
from mobrob_gym.world.realism import REALISM_PRESETS

__all__ = ["REALISM_LEVELS", "VERSIONS", "VERSION_DEFAULTS", "compose", "realism_overrides"]

REALISM_LEVELS = ("ideal", "realistic", "harsh")
VERSIONS = (0, 1)
_WORLD_PRESET = {"ideal": "off", "realistic": "realistic", "harsh": "harsh"}

# The v1 scan field is scaled by a fixed range, so that one observation means the same at every
# realism level (a model trained on "realistic" runs on "ideal" and "harsh"): 12 m, the range of
# the realistic scanner (SLAMTEC RPLIDAR A1M8 datasheet rev. 1.0: 0.15 - 12 m).
V1_SCAN_RANGE = 12.0  # [m]

VERSION_DEFAULTS: dict[int, dict[str, Any]] = {
    0: {"realism": "ideal"},
    1: {
        "realism": "realistic",
        # the stall rule made Markovian: the clock is observed (v0 keeps it hidden)
        "episode": {"stall_observed": True},
        "observation": {
            # the scan, held on steps without a new one, so a policy (and the followers'
            # safety stop) sees what is close
            "include_scan": True,
            "hold_scan": True,
            "scan_range": V1_SCAN_RANGE,
            # the steering-angle sensor's reading (noise, backlash), not the true angle
            "measured_steering": True,
        },
    },
}


def realism_overrides(level: str, vehicle: str = "differential") -> dict[str, Any]:
    """The nested overrides of realism ``level`` for a robot of kind ``vehicle`` (a fresh copy:
    ``sensors``, ``world`` and ``localiser`` where the level changes them; the localiser's
    per-vehicle part from
    :data:`~mobrob_gym.localisation.realism.LOCALISER_VEHICLE_REALISM`; ``{}`` for
    ``ideal``)."""
    check_choice("realism", level, REALISM_LEVELS)
    out: dict[str, Any] = {}
    sensors = SENSOR_REALISM[level]
    if sensors:
        out["sensors"] = copy.deepcopy(sensors)
        # the robot of these worlds also sights the map's landmarks (reflectors or fiducials
        # along the way): what an EKF-based indoor robot fuses (the sensor sets only tune the
        # sensors; which ones the robot carries is the level's choice)
        out["sensors"]["use_beacons"] = True
    world = REALISM_PRESETS[_WORLD_PRESET[level]]
    if world.enabled:
        out["world"] = to_dict(world)
    localiser = localiser_realism(level, vehicle)
    if localiser:
        out["localiser"] = localiser
    return out


def _sub_dataclass(cls: type | None, key: str) -> type | None:
    """The dataclass type of field ``key`` of dataclass ``cls`` (None: not a dataclass field)."""
    if cls is None or not dataclasses.is_dataclass(cls):
        return None
    hints = typing.get_type_hints(cls)
    if key not in hints:
        return None
    tp = hints[key]
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return tp
    for arg in typing.get_args(tp):
        if dataclasses.is_dataclass(arg) and isinstance(arg, type):
            return arg
    return None


def merge(cls: type, base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``over`` merged into ``base`` along the fields of dataclass ``cls``: where both give a
    mapping for a dataclass-typed field, merged key by key; anything else (a plain value, a
    mapping-valued field such as ``track.spec``) is taken from ``over``. Unknown keys pass
    through (the builder names them)."""
    out = dict(base)
    for key, value in over.items():
        sub = _sub_dataclass(cls, key)
        if sub is not None and isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(sub, out[key], value)
        else:
            out[key] = value
    return out


def compose(cls: type, user: Mapping[str, Any]) -> dict[str, Any]:
    """The whole mapping of an env config: ``user`` (the config file merged with the kwargs,
    shortcuts expanded) over its version's defaults and its realism preset (see the module
    docstring). ``version`` and ``realism`` come out set."""
    version = check_int("version", user.get("version", 0), VERSIONS[0], VERSIONS[-1])
    defaults = copy.deepcopy(VERSION_DEFAULTS[int(version)])
    level = user.get("realism", defaults["realism"])
    check_choice("realism", level, REALISM_LEVELS)
    vehicle = user.get("vehicle", {})
    kind = vehicle.get("kind", "differential") if isinstance(vehicle, Mapping) else "differential"
    layered = merge(cls, defaults, realism_overrides(level, kind))
    out = merge(cls, layered, user)
    out["version"] = int(version)
    out["realism"] = level
    return out

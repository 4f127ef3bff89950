"""The localisers' per-vehicle realism defaults: where they apply and where they must not."""

from __future__ import annotations

import pytest

from mobrob_gym.envs.env_config import make_env_config
from mobrob_gym.localisation.config import LocaliserConfig
from mobrob_gym.localisation.realism import (
    LOCALISER_REALISM,
    LOCALISER_VEHICLE_REALISM,
    localiser_realism,
)
from mobrob_gym.world.vehicles import VEHICLE_KINDS

TRICYCLES = ("tricycle_front", "tricycle_rear")


def test_every_level_and_listed_vehicle_is_known():
    assert set(LOCALISER_VEHICLE_REALISM) == set(LOCALISER_REALISM)
    for level, per_vehicle in LOCALISER_VEHICLE_REALISM.items():
        assert set(per_vehicle) <= set(VEHICLE_KINDS), level


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_ideal_and_v0_have_no_per_vehicle_part(kind):
    """v0 (``ideal``) runs the v0 localisers on every vehicle: the stock config."""
    assert localiser_realism("ideal", kind) == {}
    assert make_env_config(version=0, vehicle=kind).localiser == LocaliserConfig()


@pytest.mark.parametrize("kind", VEHICLE_KINDS)
def test_v1_mcl_motion_noise_per_vehicle(kind):
    """The tricycles' and the Ackermann car's MCL get the wider distance term; every other
    field, and the differential, keep the level's shared values."""
    noise = make_env_config(version=1, vehicle=kind).localiser.mcl.motion_noise
    shared = LOCALISER_REALISM["realistic"]["mcl"]["motion_noise"]
    want_rel = 0.3 if kind in (*TRICYCLES, "ackermann") else shared["a_rel"]
    assert noise.a_rel == want_rel
    assert (noise.a_abs, noise.gyro_abs, noise.gyro_rel) == (
        shared["a_abs"], shared["gyro_abs"], shared["gyro_rel"])  # fmt: skip
    assert localiser_realism("realistic", kind)["ekf"] == LOCALISER_REALISM["realistic"]["ekf"]


def test_the_user_overrides_the_per_vehicle_default():
    cfg = make_env_config(
        version=1, vehicle="tricycle_front", localiser={"mcl": {"motion_noise": {"a_rel": 0.07}}}
    )
    assert cfg.localiser.mcl.motion_noise.a_rel == 0.07
    # and a vehicle given as a mapping is seen too
    rear = make_env_config(version=1, vehicle={"kind": "tricycle_rear"})
    assert rear.localiser.mcl.motion_noise.a_rel == 0.3


def test_localiser_realism_returns_a_fresh_copy():
    got = localiser_realism("realistic", "tricycle_front")
    got["mcl"]["motion_noise"]["a_rel"] = 99.0
    got["mcl"]["scan"]["z_hit"] = 99.0
    assert localiser_realism("realistic", "tricycle_front")["mcl"]["motion_noise"]["a_rel"] == 0.3
    assert LOCALISER_REALISM["realistic"]["mcl"]["scan"]["z_hit"] == 0.5

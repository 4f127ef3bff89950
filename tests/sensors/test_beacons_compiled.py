"""The compiled beacon sensor (:meth:`BeaconSensor.read`) against its numpy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.sensors.beacons import BeaconConfig, BeaconSensor, segments_blocked

CONFIGS = [
    BeaconConfig(),
    BeaconConfig(max_range=4.0, detect_prob=0.7, range_std=0.3, anonymous=True),
    BeaconConfig(fov=math.pi / 2, line_of_sight=False, bearing_std=0.5),
    BeaconConfig(fov=math.pi, detect_prob=0.9, range_std=2.0, anonymous=True),  # ranges clip at 0
]


def _walls(rng: np.random.Generator) -> np.ndarray:
    a = rng.uniform(-5.0, 5.0, (30, 2))
    return np.hstack([a, a + rng.normal(0.0, 1.5, (30, 2))])


@pytest.mark.parametrize("k", range(len(CONFIGS)))
def test_compiled_read_is_the_numpy_read_row_for_row_and_draw_for_draw(k: int) -> None:
    rng = np.random.default_rng(k)
    walls = _walls(rng)
    walls[0] = (-1.0, 0.0, 1.0, 0.0)  # a landmark on a wall's end below: t = 1 does not block
    sensor = BeaconSensor(CONFIGS[k], walls)
    seen = 0
    for trial in range(200):
        lm = rng.uniform(-5.0, 5.0, (int(rng.integers(0, 12)), 2))
        if trial % 7 == 0 and lm.shape[0]:
            lm[0] = walls[0, 2:]
        pose = np.array([*rng.uniform(-5.0, 5.0, 2), rng.uniform(-4.0, 4.0)])
        a, b = np.random.default_rng(trial), np.random.default_rng(trial)
        got = sensor.read(pose, lm, a)
        want = sensor.read_numpy(pose, lm, b)
        assert got.shape == want.shape
        assert np.array_equal(got, want)
        assert a.bit_generator.state == b.bit_generator.state  # the same draws
        seen += got.shape[0]
    assert seen > 50  # the comparison saw sightings, not only empty scans


def test_the_kernel_blocks_exactly_where_segments_blocked_does() -> None:
    rng = np.random.default_rng(9)
    walls = _walls(rng)
    sensor = BeaconSensor(BeaconConfig(max_range=100.0, detect_prob=1.0), walls)
    for _ in range(100):
        lm = rng.uniform(-5.0, 5.0, (10, 2))
        pose = np.array([*rng.uniform(-5.0, 5.0, 2), 0.0])
        visible = ~segments_blocked(pose[:2], lm, walls)
        got = sensor.read(pose, lm, np.random.default_rng(0))
        assert got[:, 0].astype(int).tolist() == np.flatnonzero(visible).tolist()

"""Whatever the observation, a controller returns float32 actions in [-1, 1], never NaN."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from baseline_helpers import make_description

from baselines import CONTROLLER_NAMES, applies_to, make_controller
from mobrob_gym.world import VEHICLE_KINDS

PAIRS = [
    (name, kind)
    for name in CONTROLLER_NAMES
    for kind in VEHICLE_KINDS
    if applies_to(name, make_description(kind).vehicle)
]


def _nasty_batch(rng: np.random.Generator, d: int, n: int) -> np.ndarray:
    """Random, out-of-bounds, extreme, zero, NaN and inf observations."""
    rows = [
        rng.uniform(-1.0, 1.0, (n, d)),
        rng.uniform(-3.0, 3.0, (n, d)),
        rng.choice([-1e30, -1.0, 0.0, 1.0, 1e30], size=(n, d)),
        np.zeros((1, d)),
        np.ones((1, d)),
        -np.ones((1, d)),
    ]
    bad = rng.uniform(-1.0, 1.0, (n, d))
    mask = rng.random((n, d)) < 0.3
    bad[mask] = rng.choice([np.nan, np.inf, -np.inf], size=int(mask.sum()))
    rows.append(bad)
    rows.append(np.full((1, d), np.nan))
    return np.concatenate(rows).astype(np.float32)


def _check(action: np.ndarray, shape: tuple[int, ...]) -> None:
    assert action.shape == shape
    assert action.dtype == np.float32
    assert np.isfinite(action).all()
    assert (np.abs(action) <= 1.0).all()


@pytest.mark.parametrize(("name", "kind"), PAIRS)
def test_fuzz_batch_and_single(name: str, kind: str) -> None:
    rng = np.random.default_rng(zlib.crc32(f"{name}/{kind}".encode()))
    desc = make_description(kind)
    ctrl = make_controller(name, desc)
    obs = _nasty_batch(rng, desc.layout.size, 32)
    for step in range(5):  # several steps: integrators and phases see the garbage too
        starts = rng.random(obs.shape[0]) < 0.2 if step else None
        action, state = ctrl.predict(obs, episode_start=starts)
        _check(action, (obs.shape[0], 2))
        assert state is None
        obs = obs[rng.permutation(obs.shape[0])]
    for row in obs[:10]:
        action, _ = ctrl.predict(row)
        _check(action, (2,))


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_fuzz_dict_observations(name: str) -> None:
    desc = make_description("differential", mode="dict")
    ctrl = make_controller(name, desc)
    rng = np.random.default_rng(3)
    flat = _nasty_batch(rng, desc.layout.size, 8)
    obs = desc.layout.to_dict_obs(flat.T)  # fields of shape (size, n): transpose back below
    obs = {k: v.T for k, v in obs.items()}
    action, _ = ctrl.predict(obs)
    _check(action, (flat.shape[0], 2))


def test_wrong_size_observation_says_what_fits() -> None:
    ctrl = make_controller("pid", make_description("differential"))
    with pytest.raises(ValueError, match="layout"):
        ctrl.predict(np.zeros(5, dtype=np.float32))

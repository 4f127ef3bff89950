"""mobrob_gym/envs/episode.py: a seeded reset does not depend on what the env did before.

The per-env cache keeps only what every seed shares (a named track's path, a corridor map's
walls, the localiser's field of one map geometry) or keys it by the seed it was drawn from.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym  # noqa: F401  (registers the ids)
from mobrob_gym.envs.env_config import make_env_config
from mobrob_gym.envs.episode import build_episode
from mobrob_gym.world.map_generators import MAP_KINDS

TRACKS = ("figure_eight", "random")  # a named (cached) track and a random (never cached) one


def _rollout(env: gym.Env, seed: int, steps: int = 15) -> list[np.ndarray]:
    """Observations and true poses of a few steps after ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    out = [obs, info["true_pose"]]
    for _ in range(steps):
        obs, _, _, _, info = env.step(np.array([0.5, 0.1], dtype=np.float32))
        out += [obs, info["true_pose"]]
    return out


@pytest.mark.parametrize("track", TRACKS)
@pytest.mark.parametrize("kind", sorted(MAP_KINDS))
def test_a_reused_env_resets_as_a_fresh_one(kind: str, track: str) -> None:
    # beacons on: the landmarks (drawn per seed on every kind) reach the estimate
    kwargs = {"map": kind, "track": track, "sensors": {"use_beacons": True}}
    reused = gym.make("mobrob_gym/PathFollow-v0", **kwargs)
    _rollout(reused, 1)
    obs_a = _rollout(reused, 2)
    fresh = gym.make("mobrob_gym/PathFollow-v0", **kwargs)
    obs_b = _rollout(fresh, 2)
    for a, b in zip(obs_a, obs_b, strict=True):
        np.testing.assert_array_equal(a, b)
    reused.close()
    fresh.close()


def _seeds(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 2**63 - 1, size=6)


@pytest.mark.parametrize("kind", sorted(MAP_KINDS))
def test_the_cache_keeps_only_seed_independent_parts(kind: str) -> None:
    """Over seeds, a corridor map keeps its walls and field (its landmarks are redrawn); the
    other kinds redraw their layout per seed and reuse it when the seed comes again."""
    cfg = make_env_config(map=kind, track="figure_eight")
    cache: dict = {}
    first = build_episode(cfg, _seeds(1), cache)
    second = build_episode(cfg, _seeds(2), cache)
    again = build_episode(cfg, _seeds(1), cache)
    assert second.path is first.path  # a named track: built once
    assert not np.array_equal(first.map.landmarks, second.map.landmarks)  # drawn per seed
    np.testing.assert_array_equal(again.map.landmarks, first.map.landmarks)
    if kind == "corridor":
        np.testing.assert_array_equal(second.map.walls, first.map.walls)
        assert second.localiser.field is first.localiser.field
    else:
        assert not np.array_equal(first.map.walls, second.map.walls)
        assert second.localiser.field is not first.localiser.field
    assert again.localiser.field is first.localiser.field  # the same seed: a cache hit
    fresh = build_episode(cfg, _seeds(2), {})  # what a fresh env builds
    np.testing.assert_array_equal(fresh.map.walls, second.map.walls)
    np.testing.assert_array_equal(fresh.map.landmarks, second.map.landmarks)
    np.testing.assert_array_equal(fresh.localiser.field.log_table, second.localiser.field.log_table)


def test_the_cache_stays_bounded() -> None:
    from mobrob_gym.envs import episode

    cfg = make_env_config(map="rooms", track="circle")
    cache: dict = {}
    for seed in range(episode._MAX_CACHED + 4):
        build_episode(cfg, _seeds(seed), cache)
    assert len(cache["maps"]) == episode._MAX_CACHED
    assert len(cache["paths"]) == 1


def test_a_reused_v1_env_resets_as_a_fresh_one() -> None:
    """v1's default (random track, people, clutter, map error; the path's kept samplings and
    the indexed placement tests): the episode after seed 2 is the same after seed 1."""
    reused = gym.make("mobrob_gym/PathFollow-v1")
    _rollout(reused, 1)
    obs_a = _rollout(reused, 2)
    fresh = gym.make("mobrob_gym/PathFollow-v1")
    obs_b = _rollout(fresh, 2)
    for a, b in zip(obs_a, obs_b, strict=True):
        np.testing.assert_array_equal(a, b)
    reused.close()
    fresh.close()

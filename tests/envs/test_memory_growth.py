"""No memory growth with episodes: a reset frees the previous world by reference counting.

pymunk 7 gives every shape, body and collision handler a cffi handle to itself, a reference
cycle, so a dropped world used to wait for one of Python's rare full collections; in a vector
env's worker the piles of late-freed chipmunk memory grew the process 10-20 KB per episode
(issue 17, item 12). ``World.close`` (called by every reset) now breaks those cycles. These tests
run with the cyclic collector off, so only reference counting frees anything.
"""

from __future__ import annotations

import gc
import tracemalloc
import weakref

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym  # noqa: F401

IDS = ("mobrob_gym/PathFollow-v0", "mobrob_gym/PathFollow-v1")


def _episode(env, rng) -> None:
    env.reset()
    for _ in range(2):
        env.step(rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32))


@pytest.mark.parametrize("env_id", IDS)
def test_a_reset_frees_the_previous_world_without_the_cyclic_collector(env_id: str) -> None:
    env = gym.make(env_id, disable_env_checker=True)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    world = env.unwrapped.episode_view.world
    refs = [weakref.ref(o) for o in (world, world.space, world.vehicle.body)]
    refs += [weakref.ref(s) for s in list(world.space.shapes)[:20]]  # walls, robot
    del world
    gc.collect()
    gc.disable()
    try:
        _episode(env, rng)
        alive = [r() for r in refs if r() is not None]
        assert alive == [], f"{len(alive)} objects of the old world wait for the cyclic gc"
    finally:
        gc.enable()
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_traced_memory_does_not_grow_with_episodes(env_id: str) -> None:
    """Python-side allocations after 50 and after 100 more episodes (random tracks, a new map,
    field and pymunk world each), the cyclic collector off: the same, within 0.3 MiB (before
    the fix: +3.4 MiB per 50 v0 episodes, all of it pymunk objects waiting for the gc)."""
    env = gym.make(env_id, disable_env_checker=True)
    rng = np.random.default_rng(1)
    env.reset(seed=1)
    for _ in range(10):
        _episode(env, rng)  # caches that fill once (the field tables, lru caches) fill here
    gc.collect()
    gc.disable()
    tracemalloc.start()
    try:
        for _ in range(50):
            _episode(env, rng)
        first = tracemalloc.get_traced_memory()[0]
        for _ in range(50):
            _episode(env, rng)
        second = tracemalloc.get_traced_memory()[0]
        gc.set_debug(gc.DEBUG_SAVEALL)
        gc.collect()
        pymunk_garbage = [o for o in gc.garbage if type(o).__module__.startswith("pymunk")]
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
        tracemalloc.stop()
        gc.enable()
        env.close()
    assert pymunk_garbage == []
    assert second - first < 0.3 * 2**20, (first, second)


def test_a_closed_world_steps_an_empty_space() -> None:
    """After close the world's space is an empty one (the old one's C user data is gone):
    stepping it is harmless and moves nothing."""
    env = gym.make("mobrob_gym/PathFollow-v0", disable_env_checker=True)
    env.reset(seed=0)
    world = env.unwrapped.episode_view.world
    env.close()
    assert len(world.space.shapes) == 0 and len(world.space.bodies) == 0
    world.step_control(5)
    world.close()  # idempotent

"""Teleoperation (``mobrob play``): keys to actions, scripted and pygame-event sessions,
kidnap / reset / quit, dead reckoning beside MCL, and the saved frame."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import mobrob_gym  # noqa: F401  (registers the ids)
from mobrob_gym.angles import wrap_angle
from mobrob_gym.rendering.palette import COLOURS
from mobrob_gym.rendering.teleop import Teleop, WithDeadReckoning
from mobrob_gym.rendering.teleop_keys import (
    KeyScript,
    action_for,
    control_of,
    keys_to_action,
    parse_keys,
    parse_script,
)

FREE = {"corridor_margin": 1000.0, "stall_time": 3600.0, "time_limit": 3600.0}


def make_env(**kw):
    kw.setdefault("track", "square")
    kw.setdefault("localiser", "odometry")
    kw.setdefault("render_size", 240)
    return gym.make("mobrob_gym/PathFollow-v0", episode=FREE, disable_env_checker=True, **kw)


def colour_pixels(frame: np.ndarray, name: str, tol: int = 0) -> int:
    diff = np.abs(frame.astype(int) - np.asarray(COLOURS[name])[None, None, :]).max(axis=2)
    return int((diff <= tol).sum())


# -- keys (no env) -----------------------------------------------------------------------------


def test_keys_and_script_forms_give_the_same_steps():
    compact = parse_keys("up*3 w+a*2 k - q")
    lines = parse_script("0 up   # forward\n3 forward+left\n\n5 kidnap\n6 -\n7 esc\n")
    assert compact == lines
    assert compact.length == 8
    assert compact.at(0) == (frozenset({"forward"}), frozenset())
    assert compact.at(4) == (frozenset({"forward", "left"}), frozenset())
    assert compact.at(5) == (frozenset(), frozenset({"kidnap"}))
    assert compact.at(6) == (frozenset(), frozenset())
    assert compact.at(7) == (frozenset(), frozenset({"quit"}))
    held_taps = KeyScript.of({0: "up", 2: ["up", "k"]})
    assert held_taps.at(2) == (frozenset({"forward"}), frozenset({"kidnap"}))  # held and a tap
    assert held_taps.at(3) == (frozenset({"forward"}), frozenset())  # held, the tap once
    assert held_taps.length == 3


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: parse_keys("up*0"), r"repeat after '\*' must be an integer >= 1"),
        (lambda: parse_keys("upp*3"), "unknown key 'upp'; did you mean 'up'"),
        (lambda: parse_keys(""), "--keys is empty"),
        (lambda: parse_script("0 up\n0 left\n"), "increasing"),
        (lambda: parse_script("ten up\n"), "line 1: expected 'STEP KEYS'"),
        (lambda: parse_script("# nothing\n"), "no 'STEP KEYS' line"),
        (lambda: control_of("space"), "unknown key 'space'"),
    ],
)
def test_script_mistakes_are_named(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize("kind", ["differential", "tricycle_front", "ackermann", "tricycle_rear"])
def test_action_signs_per_vehicle(kind):
    fwd = action_for({"forward"}, kind, speed=0.5)
    assert fwd.dtype == np.float32 and fwd.tolist() == [0.5, 0.0]
    assert action_for({"back"}, kind).tolist() == pytest.approx([-0.6, 0.0])
    assert action_for({"forward", "back", "left", "right"}, kind).tolist() == [0.0, 0.0]
    left = action_for({"left"}, kind)[1]
    # the rear-steered tricycle turns left on a negative action (the env's docstring)
    assert left == (-1.0 if kind == "tricycle_rear" else 1.0)
    assert action_for({"right"}, kind, turn=0.5)[1] == -0.5 * left


def test_keys_to_action_is_what_gymnasium_play_accepts(monkeypatch):
    """gymnasium.utils.play.play takes the mapping as it is (a QUIT posted first ends it
    after its first frame)."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    import pygame

    mapping = keys_to_action("differential")
    assert len(mapping) == 2**8 - 1  # every combination of the 8 driving keys
    assert mapping[(pygame.K_UP,)].tolist() == pytest.approx([0.6, 0.0])
    assert mapping[tuple(sorted((pygame.K_w, pygame.K_a)))].tolist() == pytest.approx([0.6, 1.0])
    import warnings

    import matplotlib

    backend = matplotlib.get_backend()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # its import switches matplotlib to TkAgg
            from gymnasium.utils.play import play
        env = make_env(render_mode="rgb_array")
        pygame.display.init()
        pygame.event.post(pygame.event.Event(pygame.QUIT))
        play(env, keys_to_action=mapping, noop=np.zeros(2, np.float32), fps=1000)
        assert env.unwrapped.episode_view is not None  # it reset the env and drew a frame
        env.close()
    finally:
        matplotlib.use(backend)  # the other tests of this process plot with Agg


# -- sessions ----------------------------------------------------------------------------------


def test_forward_moves_along_the_heading_and_turn_keys_turn_the_right_way():
    env = make_env()
    script = parse_keys("up*30 - left*15 - right*15")
    result = Teleop(env, mode="rgb_array", script=script, record=True).run()
    env.close()
    assert result.ended_by == "script" and result.steps == script.length == 62
    assert result.episodes == 1
    h = result.history
    start = h[0].true_pose
    end_fwd = h[29].true_pose
    along = (end_fwd[:2] - start[:2]) @ [math.cos(start[2]), math.sin(start[2])]
    across = (end_fwd[:2] - start[:2]) @ [-math.sin(start[2]), math.cos(start[2])]
    assert along > 0.3 and abs(across) < 0.1 * along  # [m]
    assert all(r.action.tolist() == pytest.approx([0.6, 0.0]) for r in h[:30])
    d_left = wrap_angle(h[45].true_pose[2] - h[30].true_pose[2])
    d_right = wrap_angle(h[61].true_pose[2] - h[46].true_pose[2])
    assert d_left > 0.2 and d_right < -0.2  # [rad] counter-clockwise, then clockwise


@pytest.mark.parametrize("kind", ["ackermann", "tricycle_rear"])
def test_steered_vehicles_turn_left_on_the_left_key(kind):
    env = make_env(vehicle=kind)
    result = Teleop(env, mode="rgb_array", script=parse_keys("up*5 up+left*25"), record=True).run()
    env.close()
    h = result.history
    assert wrap_angle(h[-1].true_pose[2] - h[5].true_pose[2]) > 0.1  # [rad] to the left
    assert h[-1].action[1] == (-1.0 if kind == "tricycle_rear" else 1.0)


def test_kidnap_reset_quit_with_mcl_and_dead_reckoning_beside(tmp_path):
    env = make_env(localiser="mcl", render={"particle_size": 4})
    script = parse_keys("up*20 k up*20 r up*5 q up*50")
    session = Teleop(env, mode="rgb_array", script=script, record=True)
    assert isinstance(env.unwrapped.episode_view.localiser, WithDeadReckoning)
    result = session.run()
    # ticks 0-19 up, 20 k (no driving key), 21-40 up, 41 r, 42-46 up, 47 q
    assert result.ended_by == "quit" and result.steps == 47  # the 'q' ends it, not the script
    assert result.episodes == 2 and result.kidnaps == 1
    h = result.history
    # kidnap: the true pose jumps at the next step (along the path), dead reckoning does not
    jump = np.hypot(*(h[20].true_pose[:2] - h[19].true_pose[:2]))
    ghost_step = np.hypot(*(h[20].ghost[:2] - h[19].ghost[:2]))
    assert jump > 1.0 and ghost_step < 0.1 and h[20].kidnapped and not h[19].kidnapped
    dr_error = np.hypot(*(h[40].ghost[:2] - h[40].true_pose[:2]))
    assert dr_error > 1.0  # dead reckoning carries on from where it was
    # reset: the same episode again, from the same start
    first = Teleop(make_env(localiser="mcl"), mode="rgb_array", script=parse_keys("-"),
                   record=True).run().history[0]  # fmt: skip
    np.testing.assert_array_equal(h[41].true_pose, first.true_pose)
    assert h[41].episode == 2 and not h[41].kidnapped
    # the last frame: particles and dead reckoning drawn, saved as a PNG
    frame = result.frame
    assert frame.shape == (240, 240, 3)
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "teleop.png", frame)
    assert iio.imread(tmp_path / "teleop.png").shape == (240, 240, 3)
    assert colour_pixels(frame[:170], "ghost", tol=30) > 10
    assert colour_pixels(frame[:170], "particle", tol=30) > 5
    env.close()


def test_dead_reckoning_beside_changes_nothing_of_the_episode():
    script = parse_keys("up*15 up+left*15")
    runs = []
    for ghost in (True, False):
        env = make_env(localiser="mcl")
        runs.append(Teleop(env, mode="rgb_array", script=script, ghost=ghost, record=True).run())
        env.close()
    with_dr, alone = runs
    assert alone.history[0].ghost is None
    for a, b in zip(with_dr.history, alone.history, strict=True):
        np.testing.assert_array_equal(a.true_pose, b.true_pose)
        np.testing.assert_array_equal(a.estimate, b.estimate)


def test_human_session_reads_posted_pygame_key_events(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    import pygame

    env = make_env()
    session = Teleop(env, mode="human", fps=1000, record=True)  # the window opens at reset
    post = pygame.event.post
    post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP))
    for _ in range(20):
        assert session.tick()
    post(pygame.event.Event(pygame.KEYUP, key=pygame.K_UP))
    post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_a))
    for _ in range(10):
        assert session.tick()
    post(pygame.event.Event(pygame.KEYUP, key=pygame.K_a))
    post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE))
    assert not session.tick()
    session.close()
    env.close()
    h = session.result.history
    assert session.result.ended_by == "quit" and len(h) == 30
    assert all(r.held == {"forward"} for r in h[:20]) and all(r.held == {"left"} for r in h[20:])
    assert h[19].true_pose[0] - h[0].true_pose[0] > 0.2  # the square starts along +x
    assert wrap_angle(h[29].true_pose[2] - h[20].true_pose[2]) > 0.1
    assert session.result.frame.shape == (240, 240, 3)  # the window's last frame


def test_session_argument_checks():
    env = make_env()
    with pytest.raises(ValueError, match="give a script"):
        Teleop(env, mode="rgb_array")
    with pytest.raises(ValueError, match=r"speed must be in \(0, 1\]"):
        Teleop(env, mode="rgb_array", script=parse_keys("up"), speed=2.0)
    env.close()
    human = make_env(render_mode="human")
    with pytest.raises(ValueError, match="without render_mode='human'"):
        Teleop(human, mode="rgb_array", script=parse_keys("up"))
    human.close()

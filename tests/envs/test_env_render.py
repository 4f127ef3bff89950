"""Rendering through the env: a frame of each vehicle, with the parts the docstring lists."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from mobrob_gym.envs import VEHICLE_ENV_IDS
from mobrob_gym.rendering.palette import COLOURS

TRAILS = ("true_trail", "estimate_trail")


def _has_colour(frame: np.ndarray, rgb, tol: int = 10) -> int:
    diff = np.abs(frame.astype(int) - np.asarray(rgb, dtype=int)[None, None, :]).max(axis=2)
    return int((diff <= tol).sum())


@pytest.mark.parametrize("vehicle", list(VEHICLE_ENV_IDS))
def test_rgb_frame_of_each_vehicle(vehicle, tmp_path, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make(
        VEHICLE_ENV_IDS[vehicle],
        track="s_curve",
        render_mode="rgb_array",
        start={"localiser_mode": "global"},
    )
    env.reset(seed=0)  # a global belief: particles all over the map
    env.step(np.array([0.6, 0.1]))
    frame = env.render()
    assert frame.shape == (600, 600, 3) and frame.dtype == np.uint8
    import imageio.v3 as iio

    iio.imwrite(tmp_path / f"{vehicle}.png", frame)
    for part in ("wall", "path", "particle", "estimate"):
        key = next(k for k in COLOURS if k.startswith(part))
        # the colour key (bottom right) shows every colour: look above it
        assert _has_colour(frame[:480], COLOURS[key], tol=40) > 0, f"no {part} pixels drawn"
    env.close()


def test_human_mode_headless(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make("mobrob_gym/PathFollow-v0", track="line", render_mode="human")
    env.reset(seed=0)
    env.step(np.array([0.5, 0.0]))
    assert env.render() is None
    env.close()


def test_the_trail_grows_with_the_steps_and_is_drawn(tmp_path, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make(
        "mobrob_gym/PathFollow-v0", track="circle", localiser="odometry", render_mode="rgb_array"
    )

    def trail_pixels(frame: np.ndarray) -> int:
        return sum(_has_colour(frame[:480], COLOURS[k], tol=5) for k in TRAILS)

    env.reset(seed=0)
    before = trail_pixels(env.render())
    for _ in range(80):
        env.step(np.array([0.8, 0.2]))
    frame = env.render()
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "trail.png", frame)
    assert before == 0 and trail_pixels(frame) > 50  # about 3 m of trail, 1 px wide
    env.close()


def _v1_like_view(env, seed: int = 1):
    """The env's episode view with a realistic world built beside it (people, clutter, map
    error, floor patches): what the v1 episode's view holds."""
    import dataclasses

    from mobrob_gym.world import make_vehicle
    from mobrob_gym.world.ground import Ground
    from mobrob_gym.world.realism import HARSH, build_world_parts
    from mobrob_gym.world.world import World

    view = env.unwrapped.episode_view
    parts = build_world_parts(
        HARSH, view.map, view.path, np.random.default_rng(seed), view.true_pose[:2]
    )
    world = World(
        parts.world_walls,
        make_vehicle("differential"),
        env.unwrapped.config.physics,
        Ground(0.8, parts.patches),
        view.true_pose,
        clutter=parts.clutter,
        people=parts.people,
    )
    world.step_control(5)  # the people walk a step: they have velocities
    return dataclasses.replace(
        view, world=world, localiser_map=parts.localiser_map, world_parts=parts
    ), world


def test_v1_world_parts_are_drawn_from_the_view(monkeypatch, tmp_path):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    from mobrob_gym.envs.scene import make_scene
    from mobrob_gym.render import Renderer

    env = gym.make("mobrob_gym/PathFollow-v0", map="rooms", track="s_curve")
    env.reset(seed=1)
    plain_scene = make_scene(env.unwrapped.episode_view)
    for name in ("people", "clutter_boxes", "clutter_circles", "map_walls", "patch_rects"):
        assert getattr(plain_scene, name) is None, name  # v0: none of the new parts
    view, world = _v1_like_view(env)
    scene = make_scene(view)
    assert len(scene.people) == len(world.people) and scene.map_walls is not None
    assert len(scene.clutter_boxes) + len(scene.clutter_circles) == len(world.clutter)
    renderer = Renderer(600, 600, bounds=view.map.bounds, legend=False, panel=False)
    frame = renderer.draw(scene)
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "v1.png", frame)
    person = np.array(COLOURS["person"], dtype=np.uint8)
    hits = 0
    for x, y in world.people.positions:  # a disc around each person's centre
        c, r = renderer.view.to_screen(np.array([x, y])).astype(int)
        if 2 <= r < 598 and 2 <= c < 598:
            hits += int((frame[r - 2 : r + 3, c - 2 : c + 3] == person).all(-1).any())
    assert hits >= len(world.people) - 1  # (one may stand under the robot or the panel)
    assert _has_colour(frame, COLOURS["clutter"], tol=0) > 0
    assert _has_colour(frame, COLOURS["map_wall"], tol=0) > 0
    env.close()


def test_dropped_beams_of_a_realistic_scanner_reach_the_scene(monkeypatch, tmp_path):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    from mobrob_gym.envs.scene import make_scene
    from mobrob_gym.sensors.realism import SENSOR_REALISM

    env = gym.make("mobrob_gym/PathFollow-v0", sensors=SENSOR_REALISM["harsh"],
                   render_mode="rgb_array")  # fmt: skip
    env.reset(seed=0)
    seen = 0
    for _ in range(80):
        env.step(np.array([0.3, 0.0]))
        view = env.unwrapped.episode_view
        dropped = view.readings.scan_dropped
        if view.readings.ranges is not None and dropped is not None and dropped.any():
            scene = make_scene(view)
            np.testing.assert_array_equal(scene.scan_dropped, dropped)
            frame = env.render()
            import imageio.v3 as iio

            iio.imwrite(tmp_path / "dropped.png", frame)
            # the dropped beams run to max range (12 m, off the map's frame): faint lines
            assert _has_colour(frame, COLOURS["beam_dropped"], tol=0) > 0
            seen += 1
            break
    assert seen, "no dropped beam in 80 steps of the harsh scanner"
    env.close()


def test_followed_zoomed_view_centres_the_robot_and_shows_converged_particles(
    tmp_path, monkeypatch
):
    """render={"follow": True, "zoom": 4}: after driving over 3 m the robot is mid-frame at 4x
    the whole-map scale, and the tracking MCL's converged particles show (particle colour)."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    size = 300
    whole = gym.make("mobrob_gym/PathFollow-v0", track="line", render_mode="rgb_array",
                     render_size=size)  # fmt: skip
    env = gym.make(
        "mobrob_gym/PathFollow-v0",
        track="line",
        render_mode="rgb_array",
        render_size=size,
        render={"follow": True, "zoom": 4.0, "particle_size": 4},
    )
    for e in (whole, env):  # fmt: skip
        e.reset(seed=0)
    for _ in range(80):
        env.step(np.array([1.0, 0.0]))
    assert env.unwrapped.episode_view.true_pose[0] > 3.0  # [m] along the line
    whole.render()
    frame = env.render()
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "follow.png", frame)
    ppm = env.unwrapped._renderer.pixels_per_metre
    assert ppm == pytest.approx(4.0 * whole.unwrapped._renderer.pixels_per_metre)
    body = (frame == np.array(COLOURS["robot_body"], dtype=np.uint8)).all(-1)
    rows, cols = np.nonzero(body)
    assert abs(rows.mean() - size / 2) < 0.1 * size and abs(cols.mean() - size / 2) < 0.1 * size
    assert _has_colour(frame, COLOURS["particle"], tol=40) >= 16
    for e in (whole, env):
        e.close()


def test_render_config_changes_no_episode(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    plain = gym.make("mobrob_gym/PathFollow-v0", track="s_curve")
    drawn = gym.make("mobrob_gym/PathFollow-v0", track="s_curve", render_mode="rgb_array",
                     render_size=96, render={"follow": True, "zoom": 3.0, "particle_size": 5,
                                             "particle_alpha": 0.3, "legend": False})  # fmt: skip
    rng = np.random.default_rng(0)
    a, _ = plain.reset(seed=3)
    b, _ = drawn.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    for _ in range(25):
        action = rng.uniform(-1, 1, 2)
        a, ra, *_, ia = plain.step(action)
        b, rb, *_, ib = drawn.step(action)
        drawn.render()
        np.testing.assert_array_equal(a, b)
        assert ra == rb
        np.testing.assert_array_equal(ia["true_pose"], ib["true_pose"])
    plain.close()
    drawn.close()


def test_render_section_is_checked_with_its_key_path():
    with pytest.raises(ValueError, match=r"render\.zoom must be in"):
        gym.make("mobrob_gym/PathFollow-v0", render={"zoom": -1.0})
    with pytest.raises(ValueError, match=r"folow.*follow"):
        gym.make("mobrob_gym/PathFollow-v0", render={"folow": True})
    env = gym.make("mobrob_gym/PathFollow-v1", render={"follow": True})
    assert env.unwrapped.config.render.follow and env.unwrapped.config.render.zoom == 1.0
    env.close()

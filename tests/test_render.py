"""Tests of mobrob_gym.render: frames, geometry on screen, caching, modes, lazy pygame import."""

from __future__ import annotations

import pickle
import subprocess
import sys
import warnings

import numpy as np
import pytest

from mobrob_gym.render import COLOURS, RenderConfig, Renderer, Scene, ViewConfig, ViewTransform
from mobrob_gym.rendering.layers import CHI2_95_2DOF, covariance_ellipse, nice_step

BG = np.array(COLOURS["background"], dtype=np.uint8)


def colour_mask(frame: np.ndarray, name: str) -> np.ndarray:
    """(H, W) bool: pixels exactly of palette colour ``name``."""
    return (frame == np.array(COLOURS[name], dtype=np.uint8)).all(axis=-1)


def pixel(view: ViewTransform, xy) -> tuple[int, int]:
    """(row, column) of the pixel holding world point ``xy`` [m]."""
    c, r = view.to_screen(np.asarray(xy, dtype=float)).astype(int)
    return int(r), int(c)


def plain(width: int = 200, height: int = 200, **kw) -> Renderer:
    """A renderer on the 10 m x 10 m square, no margin (20 px/m), no legend or panel."""
    kw.setdefault("bounds", (0.0, 0.0, 10.0, 10.0))
    return Renderer(width, height, margin=0, legend=False, panel=False, **kw)


# -- the view transform (pure numpy) -----------------------------------------------------------


def test_view_keeps_aspect_ratio_y_up_and_margin():
    view = ViewTransform((0.0, 0.0, 20.0, 10.0), 600, 600, margin=20)
    assert view.scale == pytest.approx(28.0)  # (600 - 40) / 20 px/m, the limiting axis
    corners = view.to_screen(np.array([[0.0, 0.0], [20.0, 10.0]]))
    np.testing.assert_allclose(corners[0], [20.0, 300.0 + 140.0])  # bottom left, centred in y
    np.testing.assert_allclose(corners[1], [580.0, 300.0 - 140.0])  # y up: top is smaller y
    pts = np.random.default_rng(0).uniform(-5, 25, (50, 2))
    np.testing.assert_allclose(view.to_world(view.to_screen(pts)), pts, atol=1e-12)
    assert view.point(3.0, 4.0) == pytest.approx(tuple(view.to_screen(np.array([3.0, 4.0]))))


def test_view_centred_puts_the_centre_mid_canvas():
    view = ViewTransform.centred((50.0, -20.0), 4.0, 400, 300, margin=10)
    assert view.scale == pytest.approx((300 - 20) / 4.0)
    np.testing.assert_allclose(view.to_screen(np.array([50.0, -20.0])), [200.0, 150.0])


@pytest.mark.parametrize(
    "bounds", [(0, 0, 0, 1), (0, 1, 1, 0), (0, 0, float("nan"), 1), (0, 0, float("inf"), 1)]
)
def test_view_rejects_bad_bounds(bounds):
    with pytest.raises(ValueError, match="bounds"):
        ViewTransform(bounds, 100, 100)


def test_nice_step():
    assert [nice_step(x) for x in (0.7, 1.0, 1.3, 3.0, 7.0, 0.012)] == pytest.approx(
        [1.0, 1.0, 2.0, 5.0, 10.0, 0.02]
    )


def test_covariance_ellipse_is_the_95_percent_contour():
    cov = np.array([[0.09, 0.03], [0.03, 0.04]])
    mean = np.array([1.0, -2.0])
    ring = covariance_ellipse(mean, cov, n=64)
    d = ring - mean
    maha = np.einsum("ni,ij,nj->n", d, np.linalg.inv(cov), d)
    np.testing.assert_allclose(maha, CHI2_95_2DOF, rtol=1e-9)
    diag = covariance_ellipse(np.zeros(2), np.diag([1.0, 0.25]), n=400)
    assert np.abs(diag[:, 0]).max() == pytest.approx(np.sqrt(CHI2_95_2DOF), rel=1e-3)
    assert np.abs(diag[:, 1]).max() == pytest.approx(0.5 * np.sqrt(CHI2_95_2DOF), rel=1e-3)
    degenerate = covariance_ellipse(mean, np.array([[1e-4, 0.0], [0.0, -1e-12]]))
    np.testing.assert_allclose(degenerate[:, 1], mean[1], atol=1e-6)  # round-off clipped to 0


# -- Scene validation --------------------------------------------------------------------------


def test_scene_checks_shapes_and_names_the_field():
    with pytest.raises(ValueError, match=r"Scene.walls must have shape \(N, 4\)"):
        Scene(walls=np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"Scene\.robot_pose"):
        Scene(robot_pose=[1.0, 2.0])
    with pytest.raises(ValueError, match="particle_weights has 2 entries"):
        Scene(particles=np.zeros((3, 3)), particle_weights=[0.5, 0.5])
    with pytest.raises(ValueError, match="scan_max_range must be > 0"):
        Scene(scan_pose=[0, 0, 0], scan_ranges=[1.0], scan_angles=[0.0])
    with pytest.raises(ValueError, match="needs scan_pose"):
        Scene(scan_ranges=[1.0], scan_max_range=2.0)
    with pytest.raises(ValueError, match="corridor must be >= 0"):
        Scene(corridor=-0.1)
    scene = Scene(wheels=[(0, 0, 0, 0.1, 0.05)], walls=[])
    assert scene.wheels.shape == (1, 5) and scene.walls.shape == (0, 4)


def test_render_config_validation():
    with pytest.raises(ValueError, match=r"render\.width"):
        RenderConfig(width=10)
    with pytest.raises(ValueError, match=r"render\.margin"):
        RenderConfig(width=100, height=100, view=ViewConfig(margin=50))
    with pytest.raises(ValueError, match=r"render\.fps"):
        RenderConfig(fps=0)
    with pytest.raises(ValueError, match="render mode"):
        Renderer(mode="ascii")


# -- frames ------------------------------------------------------------------------------------


def test_frame_is_h_w_3_uint8_and_writable():
    frame = Renderer(320, 240, bounds=(0, 0, 4, 3)).draw(Scene())
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.flags.c_contiguous and frame.flags.writeable
    frame[0, 0] = 0  # the caller owns it


def test_wall_pixels_appear_where_the_wall_is_and_nowhere_else():
    # 20 px/m, y up: the wall y = 5 m from x = 2..8 m is the row 100 px, columns 40..160 px;
    # the wall x = 1 m from y = 7..9 m is the column 20 px, rows 20..60 px (top half)
    walls = np.array([[2.0, 5.0, 8.0, 5.0], [1.0, 7.0, 1.0, 9.0]])
    frame = plain().draw(Scene(walls=walls))
    mask = colour_mask(frame, "wall")
    rows, cols = np.nonzero(mask)
    assert mask[100, 40:161].all() and mask[20:61, 20].all()
    horizontal = cols > 30
    assert rows[horizontal].min() >= 97 and rows[horizontal].max() <= 103
    assert cols[horizontal].min() >= 37 and cols[horizontal].max() <= 163
    assert rows[~horizontal].min() >= 17 and rows[~horizontal].max() <= 63
    assert cols[~horizontal].min() >= 17 and cols[~horizontal].max() <= 23
    assert not mask[150:, :].any()  # nothing in the bottom quarter: y points up


def test_fitted_bounds_show_the_whole_map_and_refit_on_a_new_map():
    renderer = Renderer(300, 200, margin=10, legend=False, panel=False)
    room = np.array([[0, 0, 100, 0], [100, 0, 100, 50], [100, 50, 0, 50], [0, 50, 0, 0]], float)
    frame = renderer.draw(Scene(walls=room))
    cols = np.nonzero(colour_mask(frame, "wall").any(axis=0))[0]
    assert cols.min() < 20 and cols.max() > 280  # both side walls on screen, near the margin
    small = np.array([[0.0, 0.0, 1.0, 0.0]])
    frame2 = renderer.draw(Scene(walls=small))
    cols2 = np.nonzero(colour_mask(frame2, "wall").any(axis=0))[0]
    assert cols2.max() - cols2.min() > 150  # refitted: the 1 m wall spans most of the canvas


def test_static_background_cache_follows_map_changes():
    renderer = plain()
    a = renderer.draw(Scene(walls=[[2.0, 5.0, 8.0, 5.0]]))
    b = renderer.draw(Scene(walls=[[2.0, 2.0, 8.0, 2.0]]))
    assert colour_mask(a, "wall")[100, 100] and not colour_mask(b, "wall")[100, 100]
    assert colour_mask(b, "wall")[160, 100]
    c = renderer.draw(Scene(walls=[[2.0, 5.0, 8.0, 5.0]]))
    np.testing.assert_array_equal(a, c)


def test_particles_appear_around_their_position_with_opacity_by_weight():
    rng = np.random.default_rng(1)
    parts = np.column_stack([rng.normal(5.0, 0.3, (300, 2)), rng.uniform(-np.pi, np.pi, 300)])
    renderer = plain()
    empty = renderer.draw(Scene())
    frame = renderer.draw(Scene(particles=parts))
    changed = (frame != empty).any(axis=-1)
    rows, cols = np.nonzero(changed)
    lo = renderer.view.to_screen(parts[:, :2]).min(axis=0) - 6
    hi = renderer.view.to_screen(parts[:, :2]).max(axis=0) + 6
    assert changed.sum() > 300
    assert cols.min() >= lo[0] and cols.max() <= hi[0] and rows.min() >= lo[1]
    assert rows.max() <= hi[1]
    px = frame[changed].astype(int)  # purple blended into the background: green drops most
    assert (px[:, 1] < px[:, 0]).all() and (px[:, 1] < px[:, 2]).all()

    two = np.array([[2.0, 2.0, 0.0], [8.0, 8.0, 0.0]])
    frame = renderer.draw(Scene(particles=two, particle_weights=[1.0, 0.01]))
    heavy = frame[pixel(renderer.view, two[0, :2])]
    light = frame[pixel(renderer.view, two[1, :2])]
    target = np.array(COLOURS["particle"])
    assert np.abs(heavy - target).sum() == 0  # full weight: the particle colour itself
    assert np.abs(light.astype(int) - target).sum() > 100  # low weight: faint


def test_many_particles_off_screen_are_clipped():
    parts = np.array([[-100.0, 5.0, 0.0], [5.0, 1e6, 0.0], [5.0, 5.0, 1.0]])
    frame = plain().draw(Scene(particles=parts))
    assert (frame != BG).any(axis=-1).sum() > 0  # the one on screen is drawn, no IndexError


def test_beams_hit_and_miss_colours():
    scene = Scene(
        scan_pose=[5.0, 5.0, 0.0],
        scan_ranges=[2.0, 3.0],
        scan_angles=[0.0, np.pi],
        scan_max_range=3.0,
    )
    frame = plain().draw(scene)
    # origin (100, 100) px; the hit goes east to x = 7 m (140 px), the miss west to 40 px
    assert colour_mask(frame, "beam_hit")[100, 105:135].all()
    assert colour_mask(frame, "beam_miss")[100, 45:95].all()
    assert colour_mask(frame, "beam_end")[99:102, 139:142].any()
    beyond = frame[95:106, 145:]
    assert not (colour_mask(beyond, "beam_hit") | colour_mask(beyond, "beam_end")).any()


def test_robot_body_wheels_and_estimate_are_drawn():
    pose = np.array([5.0, 5.0, 0.0])
    wheels = [(5.0, 5.3, 0.0, 0.3, 0.1), (5.0, 4.7, 0.0, 0.3, 0.1)]
    scene = Scene(robot_pose=pose, robot_length=1.0, robot_width=0.5, wheels=wheels)
    renderer = plain()
    frame = renderer.draw(scene)
    assert colour_mask(frame, "robot_body")[100, 92].all()  # behind the centre (front has marker)
    for _, wy, *_ in wheels:
        assert colour_mask(frame, "wheel")[pixel(renderer.view, [5.0, wy])]
    assert colour_mask(frame, "heading")[100, 106]  # triangle towards +x (the front)

    cov = np.diag([0.25, 0.04, 0.01])
    est = Scene(estimate_pose=[5.0, 5.0, np.pi / 2], estimate_cov=cov)
    frame = renderer.draw(est)
    mask = colour_mask(frame, "estimate")
    a, b = np.sqrt(CHI2_95_2DOF) * 0.5 * 20, np.sqrt(CHI2_95_2DOF) * 0.2 * 20  # semi-axes [px]
    assert mask[99:102, int(100 + a) - 2 : int(100 + a) + 2].any()  # ellipse, wide along x
    assert not mask[int(100 + b) + 4 :, :].any()  # but short along y (arrow points up)
    assert mask[100 - 15 : 100 - 5, 99:102].any()  # heading arrow up (+y)


def test_text_panel_and_legend_draw_text():
    renderer = Renderer(300, 300, bounds=(0, 0, 10, 10), legend=False)
    base = renderer.draw(Scene())
    frame = renderer.draw(Scene(text={"t": "1.00 s", "ESS": "250 / 300"}))
    changed = (frame != base).any(axis=-1)
    rows, cols = np.nonzero(changed)
    assert changed.sum() > 100 and rows.max() < 80 and cols.max() < 150  # top left only
    with_legend = Renderer(300, 300, bounds=(0, 0, 10, 10), panel=False)
    legend = with_legend.draw(Scene(walls=[[0, 0, 1, 0]], particles=[[5.0, 5.0, 0.0]]))
    bottom_right = legend[200:, 150:]
    assert (bottom_right != base[200:, 150:]).any(axis=-1).sum() > 100


def test_missing_fonts_degrade_with_a_warning(monkeypatch):
    import pygame.font

    def broken(*_args, **_kw):
        raise RuntimeError("no font support here")

    monkeypatch.setattr(pygame.font, "Font", broken)
    renderer = Renderer(200, 200, bounds=(0, 0, 10, 10))
    with pytest.warns(RuntimeWarning, match="fonts unavailable"):
        frame = renderer.draw(Scene(text={"t": "0 s"}))
    assert frame.shape == (200, 200, 3) and renderer.fonts_available is False
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        renderer.draw(Scene(text={"t": "1 s"}))  # warned once only


def test_same_scene_gives_identical_frames_and_pickles():
    from mobrob_gym.rendering.demo import demo_scene

    scene = demo_scene(seed=3)
    renderer = Renderer(300, 300)
    first = renderer.draw(scene)
    np.testing.assert_array_equal(first, renderer.draw(scene))
    np.testing.assert_array_equal(first, Renderer(300, 300).draw(demo_scene(seed=3)))
    clone = pickle.loads(pickle.dumps(renderer))
    np.testing.assert_array_equal(first, clone.draw(scene))
    assert (first != BG).any(axis=-1).mean() > 0.1  # a real picture, not a blank frame


def test_follow_centres_on_the_robot_in_a_big_map():
    walls = np.array([[0.0, 0.0, 200.0, 0.0], [0.0, 0.0, 0.0, 200.0]])
    scene = Scene(walls=walls, robot_pose=[150.0, 120.0, 0.0], robot_length=1.0, robot_width=0.6)
    renderer = Renderer(200, 200, follow=True, view_size=5.0, margin=0, legend=False, panel=False)
    frame = renderer.draw(scene)
    assert renderer.pixels_per_metre == pytest.approx(40.0)
    assert colour_mask(frame, "robot_body")[95:105, 85:95].all()
    assert not colour_mask(frame, "wall").any()  # the walls are far out of view
    near_wall = renderer.draw(Scene(walls=walls, robot_pose=[1.0, 100.0, 0.0]))
    assert colour_mask(near_wall, "wall")[:, 55:65].any()  # x = 0 m is 40 px left of centre


def test_human_mode_headless(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    import pygame

    from mobrob_gym.rendering.demo import demo_scene

    scene = demo_scene(seed=0)
    renderer = Renderer(240, 200, mode="human", fps=1000)
    assert renderer.draw(scene) is None
    assert renderer.draw(scene) is None
    shown = pygame.surfarray.array3d(pygame.display.get_surface()).transpose(1, 0, 2)
    np.testing.assert_array_equal(shown, Renderer(240, 200).draw(scene))
    renderer.close()
    assert not pygame.display.get_init()
    renderer.close()  # twice is fine


def test_demo_script_writes_a_png(tmp_path):
    import pygame

    from mobrob_gym.rendering.demo import main

    out = tmp_path / "demo.png"
    assert main([str(out)], n_frames=2) == 0
    assert pygame.image.load(str(out)).get_size() == (600, 600)
    assert (tmp_path / "demo_follow.png").is_file()


def test_importing_the_package_does_not_import_pygame():
    code = (
        "import importlib, importlib.util, sys\n"
        "import mobrob_gym, mobrob_gym.render, mobrob_gym.rendering\n"
        "from mobrob_gym.render import Scene\n"
        "Scene(walls=[[0, 0, 1, 1]])\n"
        "if importlib.util.find_spec('mobrob_gym.envs') is not None:\n"
        "    try:\n"
        "        importlib.import_module('mobrob_gym.envs')\n"
        "    except Exception as exc:\n"
        "        print('envs import failed:', exc, file=sys.stderr)\n"
        "print('pygame' in sys.modules)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert result.stdout.strip() == "False", result.stdout + result.stderr


@pytest.mark.parametrize("bad", [1e12, np.nan, np.inf])
def test_a_diverged_belief_does_not_crash_the_renderer(bad):
    scene = Scene(
        walls=[[0.0, 0.0, 10.0, 0.0]],
        path_points=[[1.0, 1.0], [5.0, 1.0]],
        corridor=0.5,
        path_vertices=[[1.0, 1.0], [bad, 1.0]],
        robot_pose=[5.0, 5.0, 0.0],
        estimate_pose=[bad, 5.0, 0.0],
        estimate_cov=np.diag([bad, bad, bad]),
        particles=[[bad, 1.0, 0.0], [5.0, 5.0, bad]],
        particle_weights=[bad, 1.0],
        scan_pose=[5.0, 5.0, 0.0],
        scan_ranges=[bad, 1.0],
        scan_angles=[0.0, 1.0],
        scan_max_range=3.0,
        target=[bad, 0.0],
        estimate_trail=[[0.0, 0.0], [bad, 1.0]],
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        frame = plain().draw(scene)
    assert colour_mask(frame, "wall").any() and colour_mask(frame, "robot_body").any()


# -- the realistic world: people, clutter, the map error, floor patches, dropped beams -------


def _world_scene(**extra) -> Scene:
    """A 10 m room with a person, a box and a cylinder of clutter, a localiser's map with the
    right wall 0.25 m out and a door shut at y = 8 m, a slippery patch and two beams, one of
    them dropped (``extra`` replaces fields)."""
    walls = np.array([[1, 1, 9, 1], [9, 1, 9, 9], [9, 9, 1, 9], [1, 9, 1, 1]], dtype=float)
    map_walls = np.vstack([walls, [[3.0, 8.0, 5.0, 8.0]]])
    map_walls[1] = [9.25, 1.0, 9.25, 9.0]
    box = np.array([[[2.5, 2.5], [3.5, 2.5], [3.5, 3.5], [2.5, 3.5]]])
    fields = dict(
        walls=walls,
        map_walls=map_walls,
        clutter_boxes=box,
        clutter_circles=[[7.0, 3.5, 0.5]],
        patch_rects=[[6.0, 6.0, 8.0, 7.0, 0.4]],
        floor_mu=0.8,
        people=[[5.0, 5.0, 0.3]],
        people_velocities=[[1.0, 0.0]],
        scan_pose=[5.0, 2.0, 0.0],
        scan_ranges=[2.0, 3.0],
        scan_angles=[0.0, np.pi],
        scan_max_range=3.0,
        scan_dropped=[False, True],
    )
    fields.update(extra)
    return Scene(**fields)


def test_people_clutter_map_error_patches_and_dropped_beams_are_drawn_where_they_are(tmp_path):
    r = plain()
    frame = r.draw(_world_scene())
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "world.png", frame)
    view = r.view

    def at(name, xy):
        row, col = pixel(view, xy)
        return colour_mask(frame, name)[row, col]

    assert at("person", (5.0, 5.15)) and at("person", (4.8, 5.0))  # the disc
    assert at("person_outline", (5.45, 5.0))  # its velocity arrow, east
    assert at("clutter", (3.5, 3.0))  # the box's outline, orange
    for xy in ((3.0, 3.0), (7.0, 3.5)):  # inside: hatched fill
        assert at("clutter_fill", xy) or at("clutter", xy)
    assert not colour_mask(frame, "wall")[pixel(view, (3.0, 3.0))]  # not drawn as a wall
    assert at("map_wall", (4.0, 8.0))  # the door shut in the map
    assert at("map_wall", (9.25, 5.0)) and at("wall", (9.0, 5.0))  # offset wall beside truth
    row, col = pixel(view, (6.7, 6.6))  # the patch: background tinted with alpha 0.45
    a = 0.2 + 0.5 * (1 - 0.4 / 0.8)
    want = (1 - a) * BG + a * np.array(COLOURS["patch"])
    np.testing.assert_allclose(frame[row, col], want, atol=3)
    assert at("beam_dropped", (3.5, 2.0)) and at("beam_dropped_end", (2.0, 2.0))
    assert at("beam_hit", (6.0, 2.0))
    assert not colour_mask(frame, "beam_miss").any()  # the dropped beam is not a plain miss


def test_without_the_new_parts_the_frame_is_the_old_one_away_from_them():
    """The frame with the realistic parts differs from the plain one only near them."""
    base = dict(
        walls=np.array([[1, 1, 9, 1], [9, 1, 9, 9], [9, 9, 1, 9], [1, 9, 1, 1]], dtype=float),
        scan_pose=[5.0, 2.0, 0.0],
        scan_ranges=[2.0],
        scan_angles=[0.0],
        scan_max_range=3.0,
    )
    plain_frame = plain().draw(Scene(**base))
    new = dict(
        people=[[5.0, 5.0, 0.3]],
        clutter_circles=[[7.0, 7.0, 0.5]],
        patch_circles=[[3.0, 7.0, 0.5, 0.2]],
        scan_dropped=[False],
    )
    full = plain().draw(Scene(**base, **new))
    view = plain()._view_for(Scene(**base))
    rows, cols = np.mgrid[0:200, 0:200]
    world = view.to_world(np.stack([cols + 0.5, rows + 0.5], axis=-1))
    near = np.zeros((200, 200), dtype=bool)
    for cx, cy, rad in ((5.0, 5.0, 0.3 + 0.6), (7.0, 7.0, 0.5), (3.0, 7.0, 0.5)):
        near |= np.hypot(world[..., 0] - cx, world[..., 1] - cy) < rad + 0.2
    np.testing.assert_array_equal(full[~near], plain_frame[~near])
    assert (full[near] != plain_frame[near]).any()


def test_world_parts_in_the_legend_and_scene_checks():
    r = Renderer(300, 300, bounds=(0, 0, 10, 10), panel=False)
    labels = [item[0] for item in r._legend_items(_world_scene())]
    for label in ("localiser's map", "unmapped clutter", "low friction", "people", "beam dropped"):
        assert label in labels
    assert r.draw(_world_scene()).shape == (300, 300, 3)
    with pytest.raises(ValueError, match="people_velocities"):
        _world_scene(people_velocities=[[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="scan_dropped"):
        _world_scene(scan_dropped=[True])
    with pytest.raises(ValueError, match="clutter_boxes"):
        _world_scene(clutter_boxes=[[0.0, 1.0]])


# -- follow, zoom, particle style, dead reckoning beside ----------------------------------------


def test_zoom_magnifies_the_whole_map_view_about_its_centre():
    base, zoomed = plain(), plain(zoom=2.5)
    base.draw(Scene())
    frame = zoomed.draw(Scene(walls=[[4.0, 5.0, 6.0, 5.0]]))
    assert zoomed.pixels_per_metre == pytest.approx(2.5 * base.pixels_per_metre)
    assert pixel(zoomed.view, (5.0, 5.0)) == (100, 100)  # the map's centre stays mid-canvas
    cols = np.nonzero(colour_mask(frame, "wall").any(axis=0))[0]
    assert cols.min() <= 51 and cols.max() >= 149  # the 2 m wall spans 2 * 50 px


def test_follow_with_zoom_keeps_the_robot_mid_frame_wherever_it_goes():
    walls = np.array([[0.0, 0.0, 100.0, 0.0], [0.0, 100.0, 100.0, 100.0]])
    renderer = plain(bounds=(0.0, 0.0, 100.0, 100.0), follow=True, zoom=20.0)  # 2 px/m x 20
    for x, y in ((5.0, 5.0), (70.0, 30.0), (99.0, 50.0)):
        frame = renderer.draw(Scene(walls=walls, robot_pose=[x, y, 0.3], robot_length=0.5,
                                    robot_width=0.3))  # fmt: skip
        assert renderer.pixels_per_metre == pytest.approx(40.0)
        rows, cols = np.nonzero(colour_mask(frame, "robot_body"))
        assert abs(rows.mean() - 100) < 4 and abs(cols.mean() - 100) < 4  # [px]
        assert len(rows) > 0.5 * 0.5 * 0.3 * 40**2  # the body at 40 px/m: about 240 px
    side = plain(bounds=(0.0, 0.0, 100.0, 100.0), follow=True, view_size=4.0)
    side.draw(Scene(robot_pose=[50.0, 50.0, 0.0]))
    assert side.pixels_per_metre == pytest.approx(50.0)  # 200 px over 4 m


def test_particle_size_and_alpha():
    one = np.array([[5.0, 5.0, np.pi / 2]])
    for size in (1, 3, 6):
        frame = plain(particle_size=size).draw(Scene(particles=one))
        dots = colour_mask(frame, "particle")  # no weights: fully opaque
        rows, cols = np.nonzero(dots)
        assert dots.sum() == size * size, size  # the heading tick is fainter
        assert rows.max() - rows.min() == size - 1 and cols.max() - cols.min() == size - 1
    two = np.array([[2.5, 2.5, 0.0], [7.5, 7.5, 0.0]])  # off the 1 m grid lines
    renderer = plain(particle_alpha=0.2)
    frame = renderer.draw(Scene(particles=two, particle_weights=[1.0, 0.0]))
    light = frame[pixel(renderer.view, two[1, :2])].astype(float)
    want = 0.8 * BG + 0.2 * np.array(COLOURS["particle"])
    np.testing.assert_allclose(light, want, atol=2)


def test_converged_particles_show_on_top_of_the_robot_and_the_estimate():
    rng = np.random.default_rng(0)
    pose = np.array([5.0, 5.0, 0.0])
    parts = pose + rng.normal(0.0, [0.01, 0.01, 0.01], (300, 3))
    scene = Scene(robot_pose=pose, estimate_pose=pose, estimate_cov=np.diag([1e-4, 1e-4, 1e-4]),
                  particles=parts, particle_weights=np.full(300, 1 / 300))  # fmt: skip
    frame = plain(particle_size=4).draw(scene)
    assert colour_mask(frame, "particle").sum() >= 16  # at least one whole 4 x 4 dot


def test_dead_reckoning_beside_is_a_hollow_outline_with_its_ellipse():
    ghost = np.array([3.0, 3.0, 0.0])
    scene = Scene(robot_pose=[7.0, 7.0, 0.0], robot_length=1.0, robot_width=0.5,
                  ghost_pose=ghost, ghost_cov=np.diag([0.25, 0.25, 0.01]),
                  ghost_trail=[[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])  # fmt: skip
    renderer = plain()
    frame = renderer.draw(scene)
    mask = colour_mask(frame, "ghost")
    r, c = pixel(renderer.view, (2.5, 3.0))  # the body's back edge (x = 2.5 m)
    assert mask[r - 2 : r + 3, c - 2 : c + 3].any()
    r, c = pixel(renderer.view, (2.8, 3.15))  # inside the outline: not filled
    assert not mask[r, c] and (frame[r, c] == BG).all()
    ring = 3.0 + np.sqrt(CHI2_95_2DOF) * 0.5  # the 95 % ellipse's top, x = 3 m
    r, c = pixel(renderer.view, (3.0, ring))
    assert mask[r - 2 : r + 3, c - 1 : c + 2].any()
    assert colour_mask(frame, "ghost_trail")[pixel(renderer.view, (1.5, 1.5))]
    labels = [i[0] for i in renderer._legend_items(scene)]
    assert "dead reckoning" in labels
    with pytest.raises(ValueError, match=r"Scene\.ghost_pose"):
        Scene(ghost_pose=[1.0, 2.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"zoom": 0.0}, r"render\.zoom must be in \[0\.05, 100\.0\] \[-\], got 0\.0"),
        ({"follow": True, "view_size": 5.0, "zoom": 2.0}, "give one of them"),
        ({"view_size": 5.0}, r"set render\.follow=True"),
        ({"follow": True, "view_size": -1.0}, r"render\.view_size must be > 0 \[m\]"),
        ({"particle_size": 0}, r"render\.particle_size must be an integer in \[1, 15\]"),
        ({"particle_size": 2.5}, r"render\.particle_size must be an integer"),
        ({"particle_alpha": 0.0}, r"render\.particle_alpha must be in \[0\.05, 1\.0\]"),
        ({"follow": "yes"}, "render.follow must be true or false, got 'yes'"),
        ({"margin": -1}, r"render\.margin must be an integer >= 0"),
    ],
)
def test_view_config_validation_names_key_unit_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ViewConfig(**kwargs)


def test_frame_of_a_human_renderer_is_what_the_window_shows(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    from mobrob_gym.rendering.demo import demo_scene

    scene = demo_scene(seed=1)
    human = Renderer(200, 160, mode="human", fps=1000)
    assert human.frame() is None  # nothing drawn yet
    assert human.draw(scene) is None
    np.testing.assert_array_equal(human.frame(), Renderer(200, 160).draw(scene))
    human.close()

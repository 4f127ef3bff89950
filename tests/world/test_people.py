"""People: they move and stay in free space, block beams, collide apart from walls, repeat,
pickle, and refuse bad parameters or more people than the map holds."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from mobrob_gym.config import from_mapping
from mobrob_gym.sensors.raycast_world import CircleOccludingCaster, see_world
from mobrob_gym.sensors.scanner import RangeScanner, RangeScannerConfig
from mobrob_gym.world import Ground, World, make_vehicle
from mobrob_gym.world.people import People, PeopleConfig
from mobrob_gym.world.people_kernels import beside_step
from mobrob_gym.world.realism import (
    REALISTIC,
    WorldRealismConfig,
    build_world_parts,
    centre_polyline,
)


def _people(path, world_map, seed=0, **kw) -> People:
    cfg = PeopleConfig(**{"count": 6, **kw})
    centre, closed = centre_polyline(path)
    start = path.point_at(0.0)
    return People(cfg, world_map, centre, closed, np.random.default_rng(seed), start)


def _world(path, parts, kind="differential") -> World:
    x0, y0 = path.point_at(0.0)
    veh = make_vehicle(kind)
    return World(parts.world_walls, veh, ground=Ground(0.8, parts.patches),
                 start_pose=(x0, y0, float(path.heading_at(0.0))),
                 clutter=parts.clutter, people=parts.people)  # fmt: skip


def test_people_move_and_stay_in_free_space(rooms):
    path, m = rooms
    people = _people(path, m, beside_fraction=0.5, cross_rate=0.5)
    assert (people.modes == 0).any() and (people.modes == 1).any()
    start = people.positions.copy()
    robot = np.array((100.0, 100.0))  # far away: crossings and pauses allowed
    crossed = np.zeros(len(people), dtype=bool)
    for _ in range(600):  # 30 s at 20 Hz
        people.step(0.05, robot)
        assert m.is_free(people.positions, 0.95 * people.config.radius).all()
        speed = np.hypot(*people.velocities.T)
        assert np.all(speed <= np.sqrt(2.0) * people.config.speed_range[1] + 1e-9)
        crossed |= people.crossing
    assert np.all(np.hypot(*(people.positions - start).T) > 0.1)  # everyone moved
    assert crossed.any()  # beside-walkers cross now and then


def test_lane_walkers_keep_off_the_path_but_when_crossing(rooms):
    path, m = rooms
    people = _people(path, m, beside_fraction=1.0, cross_rate=0.0)
    centre, _ = centre_polyline(path)
    segs = np.hstack((centre[:-1], centre[1:]))
    from mobrob_gym.world.map_geometry import point_segment_distance

    for _ in range(400):
        people.step(0.05, np.array((100.0, 100.0)))
        assert point_segment_distance(people.positions, segs).min() > 0.3


def test_compiled_beside_step_matches_numpy(rooms):
    path, m = rooms
    a = _people(path, m, seed=3, beside_fraction=1.0, cross_rate=0.5, dwell_prob=0.5)
    b = pickle.loads(pickle.dumps(a))
    far = np.arange(6) % 3 != 0  # the robot is near two of them: they yield
    crossings = pauses = 0
    for _ in range(300):
        u = a.rng.random((6, 3))
        idx = np.flatnonzero(a.dwell <= 0.0)
        a.dwell = np.maximum(a.dwell - 0.05, 0.0)
        b.dwell = np.maximum(b.dwell - 0.05, 0.0)
        was = a.crossing.copy()
        beside_step(idx, 0.05, u, far, a.s, a.o, a.dir, a.side, a.crossing, a.dwell, a.speed,
                    a.positions, a._profile, 0.1, a._cum, a._pts, a._nrm, a._seg_len, a.length,
                    a.closed, np.cos(a.config.cross_angle), np.sin(a.config.cross_angle),
                    a.config.dwell_prob, a.config.dwell_max,
                    -np.expm1(-a.config.cross_rate * 0.05))  # fmt: skip
        b._step_beside_numpy(idx, 0.05, u, far)
        np.testing.assert_allclose(a.positions, b.positions, atol=1e-9)
        np.testing.assert_array_equal(a.crossing, b.crossing)
        np.testing.assert_allclose(a.dwell, b.dwell, atol=1e-12)
        crossings += int((a.crossing & ~was).sum())
        pauses += int((a.dwell > 0.45).sum() and 1)
    assert crossings > 3 and pauses > 0
    assert not (a.crossing[~far]).any()  # nobody near the robot started to cross


def test_compiled_wander_step_matches_numpy(rooms):
    path, m = rooms
    a = _people(path, m, seed=4, beside_fraction=0.0, pause_max=1.0)
    b = pickle.loads(pickle.dumps(a))
    robot = np.array((100.0, 100.0))
    arrivals = 0
    for _ in range(300):
        a.step(0.05, robot)
        u = b.rng.random((6, 3))
        moving = np.flatnonzero(b.dwell <= 0.0)
        b.dwell = np.maximum(b.dwell - 0.05, 0.0)
        before = b.goal.copy()
        b._step_wander(moving, 0.05, u)
        arrivals += int(np.any(b.goal != before, axis=1).sum())
        np.testing.assert_allclose(a.positions, b.positions, atol=1e-9)
        np.testing.assert_allclose(a.goal, b.goal, atol=1e-9)
        np.testing.assert_allclose(a.dwell, b.dwell, atol=1e-12)
    assert arrivals >= 3


def test_a_person_in_the_beam_shortens_it():
    walls = np.array([[5.0, -5.0, 5.0, 5.0]])
    scanner = RangeScanner(RangeScannerConfig(n_beams=8, range_std=0.0, max_range=8.0), walls)
    circles = np.array([[100.0, 100.0, 0.25]])  # nobody in sight yet
    caster = CircleOccludingCaster(scanner.caster, circles)
    ahead = int(np.argmin(np.abs(scanner.beam_angles)))
    assert caster.cast(0.0, 0.0, 0.0)[ahead] == pytest.approx(5.0)
    circles[0] = (2.0, 0.0, 0.25)  # a person 2 m ahead, updated in place
    r = caster.cast(0.0, 0.0, 0.0)
    assert r[ahead] == pytest.approx(1.75)
    others = np.delete(np.arange(8), ahead)
    np.testing.assert_allclose(r[others], scanner.caster.cast(0.0, 0.0, 0.0)[others])


def test_the_world_scanner_sees_the_people_as_they_walk(rooms):
    path, m = rooms
    person = _people(path, m, count=1, beside_fraction=1.0, cross_rate=0.0, start_clearance=0.0)
    world = World(m.walls, make_vehicle("differential"), start_pose=(0.0, 0.0, 0.0),
                  people=person)  # fmt: skip
    cfg = RangeScannerConfig(n_beams=1, fov=0.01, range_std=0.0, max_range=8.0)
    seen, bare = RangeScanner(cfg, m), RangeScanner(cfg, m)
    see_world(seen, world.obstacle_circles)
    shorter = 0
    for _ in range(40):
        world.step_control(5)
        px, py = person.positions[0]
        pose = (px - 1.0, py, 0.0)  # 1 m behind the person, looking at them
        wall = bare.scan_true(pose)[0]
        if not m.is_free(np.array([pose[:2]]), 0.05)[0] or wall <= 0.85:
            continue  # the pose is in a wall, or a wall stands between
        assert seen.scan_true(pose)[0] == pytest.approx(0.8, abs=1e-9)  # the disc's near side
        shorter += 1
    assert shorter > 10


def test_person_collisions_are_counted_apart_from_walls(rooms):
    path, m = rooms
    person = _people(path, m, count=1, beside_fraction=1.0, cross_rate=0.0, start_clearance=0.0)
    px, py = person.positions[0]
    veh = make_vehicle("differential")
    walls = np.array([[px - 3.0, py - 3.0, px - 3.0, py + 3.0]])  # a wall behind the robot
    world = World(walls, veh, start_pose=(px - 1.0, py, 0.0), people=person)
    person.dwell[:] = 1e9  # the person stands still (a long pause), after the world's reset
    veh.set_command(0.4, 0.0)
    hit = False
    for _ in range(60):
        world.step_control(5)
        hit |= world.collided_person
    assert hit and world.person_collision_count >= 1
    assert world.collision_count == 0 and not world.collided  # no wall was touched
    np.testing.assert_allclose(world.obstacle_circles[-1], (px, py, 0.2))
    veh.set_command(-0.6, 0.0)  # back into the wall: a wall collision, no person one more
    n_person = world.person_collision_count
    for _ in range(200):
        world.step_control(5)
    assert world.collision_count >= 1 and world.person_collision_count == n_person
    world.reset((px - 1.0, py, 0.0))
    assert world.person_collision_count == 0 and world.collision_count == 0


def test_same_seed_same_people_and_pickle_continues(rooms):
    path, m = rooms
    cfg = dataclasses.replace(REALISTIC, people=dataclasses.replace(REALISTIC.people, count=6))

    def run(world, n):
        out = []
        for _ in range(n):
            world.vehicle.set_command(0.4, 0.3)
            world.step_control(5)
            out.append(np.concatenate((world.vehicle.pose, world.people.positions.ravel(),
                                       [world.collided, world.collided_person])))  # fmt: skip
        return np.array(out)

    a = _world(path, build_world_parts(cfg, m, path, np.random.default_rng(9)))
    b = _world(path, build_world_parts(cfg, m, path, np.random.default_rng(9)))
    ra, rb = run(a, 200), run(b, 200)
    assert np.array_equal(ra, rb)
    clone = pickle.loads(pickle.dumps(a))
    assert np.array_equal(run(a, 200), run(clone, 200))
    assert clone.person_collision_count == a.person_collision_count
    c = _world(path, build_world_parts(cfg, m, path, np.random.default_rng(10)))
    assert not np.array_equal(run(c, 50)[:, 3:], ra[:50, 3:])
    a.reset(a.vehicle.pose)  # reset replays the people from their placement
    b2 = _world(path, build_world_parts(cfg, m, path, np.random.default_rng(9)))
    np.testing.assert_array_equal(a.people.positions, b2.people.positions)


def test_too_many_people_raise_naming_the_key(rooms):
    path, m = rooms
    with pytest.raises(ValueError, match=r"world\.people\.count"):
        _people(path, m, count=2000)


@pytest.mark.parametrize(
    ("field", "value", "key"),
    [
        ("count", -1, "world.people.count"),
        ("radius", 0.0, "world.people.radius"),
        ("speed_mean", -1.0, "world.people.speed_mean"),
        ("dwell_prob", 1.5, "world.people.dwell_prob"),
        ("lane_offset", (1.0, 0.5), "world.people.lane_offset"),
        ("min_offset", 2.0, "world.people.min_offset"),
        ("cross_angle", 3.0, "world.people.cross_angle"),
    ],
)
def test_bad_people_parameters_raise_naming_the_key(field, value, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        PeopleConfig(**{field: value})


def test_realism_config_from_mapping_names_bad_keys():
    cfg = from_mapping(WorldRealismConfig, {"people": {"count": 3}}, where="world")
    assert cfg.people.count == 3 and cfg.enabled
    assert not WorldRealismConfig().enabled
    with pytest.raises(ValueError, match=r"world\.people.*cuont"):
        from_mapping(WorldRealismConfig, {"people": {"cuont": 3}}, where="world")
    with pytest.raises(ValueError, match=r"world\.clutter\.count"):
        from_mapping(WorldRealismConfig, {"clutter": {"count": -2}}, where="world")


@pytest.mark.parametrize("beside_fraction", [0.0, 1.0])
def test_people_keep_clear_of_the_robot(rooms, beside_fraction):
    """No step ends within keep_clear of the robot closer than it began; without the rule the
    same walkers do come that close (so the test can fail)."""
    path, m = rooms
    robot = np.asarray(path.point_at(3.0), dtype=np.float64)  # on the path, where people cross
    closest = {}
    for keep in (0.0, 0.8):
        p = _people(path, m, seed=5, count=6, beside_fraction=beside_fraction, cross_rate=0.5,
                    yield_distance=0.0, keep_clear=keep, start_clearance=0.0)  # fmt: skip
        d_min = np.inf
        for _ in range(1200):
            before = np.hypot(*(p.positions - robot).T)
            p.step(0.05, robot)
            after = np.hypot(*(p.positions - robot).T)
            if keep:
                assert np.all((after >= keep) | (after >= before - 1e-12))
            d_min = min(d_min, float(after[before >= keep].min(initial=np.inf)))
        closest[keep] = d_min
    assert closest[0.0] < 0.8 <= closest[0.8]


def test_keep_clear_zero_is_the_walk_without_the_rule(rooms):
    path, m = rooms
    a = _people(path, m, seed=2, keep_clear=0.0)
    b = _people(path, m, seed=2, keep_clear=1e-300)  # the rule on, but never met
    robot = np.asarray(path.point_at(2.0), dtype=np.float64)
    for _ in range(200):
        a.step(0.05, robot)
        b.step(0.05, robot)
    np.testing.assert_array_equal(a.positions, b.positions)


@pytest.mark.parametrize("beside_fraction", [0.0, 1.0])
def test_people_blocked_by_the_robot_do_not_stand_there(rooms, beside_fraction):
    """A person kept off the robot turns round (beside-walkers, also giving up a crossing) or
    picks another waypoint (wanderers): nobody is held next to a stopped robot step after
    step, so a robot waiting for that person is not waited for in turn. (Before this rule the
    beside-walkers stood there for 25-60 s of the 60.)"""
    path, m = rooms
    robot = np.asarray(path.point_at(3.0), dtype=np.float64)
    p = _people(path, m, seed=5, count=6, beside_fraction=beside_fraction, cross_rate=0.5,
                yield_distance=0.0, keep_clear=0.8, start_clearance=0.0)  # fmt: skip
    held = np.zeros(6, dtype=int)  # consecutive steps near the robot, not moving, not pausing
    longest, blocked = 0, 0
    for _ in range(1200):
        before, pausing = p.positions.copy(), p.dwell > 0.0
        p.step(0.05, robot)
        near = np.hypot(*(p.positions - robot).T) < 0.85
        stood = near & np.all(p.positions == before, axis=1) & ~pausing
        blocked += int(stood.sum())
        held = np.where(stood, held + 1, 0)
        longest = max(longest, int(held.max()))
    assert blocked > 0  # the rule did stop people next to the robot
    assert longest <= 1, longest


def test_a_blocked_wanderers_next_waypoint_leads_away_from_the_robot(rooms):
    path, m = rooms
    p = _people(path, m, seed=3, beside_fraction=0.0)
    at = p.positions[0].copy()
    robot = at + np.array([0.5, 0.2])
    for _ in range(20):
        goal = p._new_goal(at, robot)
        if not np.array_equal(goal, at):
            assert float((goal - at) @ (at - robot)) > 0.0


@pytest.mark.parametrize(("kind", "ahead"), [("tricycle_front", 0.15), ("differential", -0.05)])
def test_people_keep_clear_of_the_robots_body_not_its_reference_point(rooms, kind, ahead):
    """The world hands the people its body's centre (footprint centre), so they keep
    ``keep_clear`` from the body: a front-steered vehicle's reference point is its rear axle,
    0.38 m behind its nose, and people who kept clear of that point stood 0.42 m before the
    nose of a robot driving at them."""
    path, m = rooms
    parts = build_world_parts(dataclasses.replace(REALISTIC), m, path, np.random.default_rng(4))
    world = _world(path, parts, kind)
    seen, expected = [], []
    step = People.step
    try:
        People.step = lambda self, period, robot_xy: seen.append(np.array(robot_xy))
        world.vehicle.set_command(0.3, 0.0)
        for _ in range(5):
            x, y, theta = world.vehicle.pose
            expected.append(world.body_centre())
            np.testing.assert_allclose(
                expected[-1], (x + ahead * np.cos(theta), y + ahead * np.sin(theta)), atol=1e-12
            )
            world.step_control(5)
    finally:
        People.step = step
    np.testing.assert_array_equal(seen, expected)  # what the people were told, every step


def test_a_blocked_wanderer_that_finds_no_way_away_keeps_looking_every_half_second(rooms):
    """A wanderer the robot blocked, whose search for a waypoint away from the robot finds
    none, stands 0.5 s and searches again for one away from the robot (not for any waypoint,
    after a waypoint pause of up to ``pause_max``: that held people beside a waiting robot
    for 10 s); when it finds one it walks on after 0.5 s."""
    path, m = rooms
    p = _people(path, m, seed=3, count=1, beside_fraction=0.0, keep_clear=0.8,
                yield_distance=0.0, start_clearance=0.0, pause_max=4.0)  # fmt: skip
    at = p.positions[0].copy()
    robot = at + np.array([0.6, 0.0])
    p.goal[0] = robot  # walking at the robot: the first step is blocked
    p.dwell[0] = 0.0
    searches, real = [], p._new_goal

    def new_goal(where, away_from=None):
        searches.append(None if away_from is None else np.array(away_from))
        if len(searches) <= 3:
            return where.copy()  # nothing found
        return real(where, away_from)

    p._new_goal = new_goal
    pauses = []
    for _ in range(200):
        before = len(searches)
        p.step(0.05, robot)
        if len(searches) > before:
            pauses.append(float(p.dwell[0]))
        if len(searches) >= 4:
            break
    assert len(searches) == 4
    assert all(a is not None and np.array_equal(a, robot) for a in searches)  # always away
    assert pauses == [0.5, 0.5, 0.5, 0.5]
    assert np.hypot(*(p.goal[0] - robot)) > np.hypot(*(at - robot))  # the way away
    p.reset()
    assert not p._retry.any() and not p._away.any()


@pytest.fixture(scope="module")
def hairpin():
    """The hairpin track (open: its end is a dead end of the corridor map): ``(path, map)``."""
    from mobrob_gym.paths import make_track
    from mobrob_gym.world.maps import make_map

    path = make_track("hairpin", corridor=0.5)
    return path, make_map("corridor", path, np.random.default_rng(2), wall_distance=1.2)


def test_people_keep_the_goal_clear(hairpin):
    """With ``goal_clearance``, no wanderer starts or picks a waypoint within it of an open
    path's end and the beside-walkers' lanes end that far before it (they turn round there),
    over a long walk; without it people do go there (what the clearance is for)."""
    path, m = hairpin
    end = np.asarray(path.point_at(path.length))

    def walk(clearance):
        p = _people(path, m, seed=5, count=8, goal_clearance=clearance, wander_range=2.0)
        near_goal = lane_max = 0.0
        goals = [p.goal[p.modes == 1].copy()]
        for _ in range(2000):
            p.step(0.05, np.array((100.0, 100.0)))  # the robot far away
            goals.append(p.goal[p.modes == 1].copy())
            lane_max = max(lane_max, float(p.s[p.modes == 0].max()))
        goals = np.concatenate(goals)
        near_goal = float(np.hypot(*(goals - end).T).min())
        return p, near_goal, lane_max

    p, near_goal, lane_max = walk(1.5)
    assert p.lane_end == pytest.approx(p.length - 1.5)
    assert near_goal >= 1.5
    assert lane_max <= p.lane_end + 1e-9 and lane_max > p.lane_end - 0.5  # they walk to it
    _, near_goal_off, lane_max_off = walk(0.0)
    assert near_goal_off < 1.5 and lane_max_off > p.lane_end  # without it they go there


def test_goal_clearance_needs_a_lane_and_is_off_on_closed_paths(hairpin, rooms):
    path, m = hairpin
    with pytest.raises(ValueError, match=r"world\.people\.goal_clearance = .* leaves no lane"):
        _people(path, m, goal_clearance=path.length + 1.0)
    with pytest.raises(ValueError, match="goal_clearance"):
        PeopleConfig(goal_clearance=-1.0)
    with pytest.raises(ValueError, match="aside_range"):
        PeopleConfig(aside_range=-0.5)
    closed_path, rooms_map = rooms
    p = _people(closed_path, rooms_map, goal_clearance=1.5)  # a closed path has no goal
    assert p.lane_end == p.length


def test_a_blocked_wanderer_steps_aside_within_aside_range(rooms):
    """With ``aside_range``, the waypoint a wanderer kept off the robot picks (one away from
    the robot) lies within that range of it along each axis; other waypoints keep
    ``wander_range``."""
    path, m = rooms
    p = _people(path, m, seed=3, beside_fraction=0.0, aside_range=0.8)
    found = far = 0
    for j in range(p.config.count):
        at = p.positions[j].copy()
        robot = at + np.array([0.5, 0.2])
        for _ in range(20):
            goal = p._new_goal(at, robot)
            if not np.array_equal(goal, at):
                found += 1
                assert np.all(np.abs(goal - at) <= 0.8)
                assert float((goal - at) @ (at - robot)) > 0.0
            free_goal = p._new_goal(at)
            far += bool(np.any(np.abs(free_goal - at) > 0.8))
    assert found > 10 and far > 10

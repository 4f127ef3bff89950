"""Kinematics: the seed's equations, vectorised; odometry models; Ackermann wheel angles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.world import (
    AckermannOdometry,
    DiffDriveOdometry,
    TricycleOdometry,
    ackermann_step,
    ackermann_wheel_angles,
    diff_drive_step,
    tricycle_step,
)


def test_diff_drive_straight_and_pure_rotation_exact():
    p = np.array([1.0, 2.0, 0.0])
    assert np.array_equal(diff_drive_step(p, 0.5, 0.5, 0.3), [1.5, 2.0, 0.0])
    # Pure rotation: wheels opposite, position unchanged, heading += (dR - dL) / S.
    q = diff_drive_step(p, 0.15 * math.pi / 4, -0.15 * math.pi / 4, 0.3)
    assert q[0] == 1.0 and q[1] == 2.0
    assert q[2] == pytest.approx(math.pi / 4, abs=1e-15)


def test_diff_drive_seed_order_theta_first():
    # One step with dtheta = 0.2: x, y use the NEW heading.
    q = diff_drive_step(np.zeros(3), 0.13, 0.07, 0.3)
    assert q[2] == pytest.approx(0.2, abs=1e-15)
    assert q[0] == pytest.approx(0.1 * math.cos(0.2), abs=1e-15)
    assert q[1] == pytest.approx(0.1 * math.sin(0.2), abs=1e-15)


@pytest.mark.parametrize("n", [2000, 20000])
def test_quarter_circle(n):
    """Many small steps of a constant-curvature drive end on the quarter circle's end point;
    the heading is exact, the position converges with the step (seed order is first order)."""
    r, s = 1.0, 0.3
    arc = r * math.pi / 2 / n  # centre-line arc per step
    pose = np.zeros(3)
    for _ in range(n):
        pose = diff_drive_step(pose, arc * (r + s / 2) / r, arc * (r - s / 2) / r, s)
    assert pose[2] == pytest.approx(math.pi / 2, abs=1e-10)
    # Exact against the seed scheme's closed form: x_N = dU sum_k cos(k dth), y_N likewise.
    dth = math.pi / 2 / n
    geo = math.sin(n * dth / 2) / math.sin(dth / 2)
    assert pose[0] == pytest.approx(arc * geo * math.cos((n + 1) * dth / 2), abs=1e-10)
    assert pose[1] == pytest.approx(arc * geo * math.sin((n + 1) * dth / 2), abs=1e-10)
    # ... which converges to the circle's end point (R, R) as the step shrinks.
    assert pose[0] == pytest.approx(1.0, abs=2.0 / n)
    assert pose[1] == pytest.approx(1.0, abs=2.0 / n)


def test_tricycle_quarter_circle_one_step_exact_heading():
    # Steering wheel on a circle: dtheta = dU sin(alpha) / l exactly.
    l, alpha = 0.3, 0.4
    d = (math.pi / 2) * l / math.sin(alpha)
    q = tricycle_step(np.zeros(3), d, alpha, l)
    assert q[2] == pytest.approx(math.pi / 2, abs=1e-15)
    assert q[0] == pytest.approx(0.0, abs=1e-15)
    assert q[1] == pytest.approx(d * math.cos(alpha), abs=1e-15)


def test_rear_steered_tricycle_turns_the_other_way():
    front = tricycle_step(np.zeros(3), 0.1, 0.3, 0.3)
    rear = tricycle_step(np.zeros(3), 0.1, 0.3, 0.3, rear_steered=True)
    assert front[2] > 0 and rear[2] == pytest.approx(-front[2], abs=1e-15)


def test_ackermann_bicycle_form_matches_tricycle_form():
    # Rear-axle travel dU = dU_s cos(delta) of the virtual steered wheel.
    l, delta, d_s = 0.32, 0.35, 0.05
    d_rear = d_s * math.cos(delta)
    a = ackermann_step(np.array([0.3, -0.2, 1.0]), d_rear, d_rear, delta, l)
    t = tricycle_step(np.array([0.3, -0.2, 1.0]), d_s, delta, l)
    np.testing.assert_allclose(a, t, rtol=0, atol=1e-15)


@pytest.mark.parametrize("fn", ["diff", "tri", "tri_rear", "ack"])
def test_vectorised_equals_single_calls(fn):
    rng = np.random.default_rng(3)
    n = 257
    poses = np.column_stack([rng.normal(size=(n, 2)), rng.uniform(-np.pi, np.pi, n)])
    a = rng.normal(0, 0.05, n)
    b = rng.normal(0, 0.05, n)
    c = rng.uniform(-0.6, 0.6, n)
    calls = {
        "diff": lambda p, i: diff_drive_step(p, a[i], b[i], 0.3),
        "tri": lambda p, i: tricycle_step(p, a[i], c[i], 0.3),
        "tri_rear": lambda p, i: tricycle_step(p, a[i], c[i], 0.3, rear_steered=True),
        "ack": lambda p, i: ackermann_step(p, a[i], b[i], c[i], 0.32),
    }
    f = calls[fn]
    batch = f(poses, slice(None))
    assert batch.shape == (n, 3)
    single = np.array([f(poses[i], i) for i in range(n)])
    np.testing.assert_array_equal(batch, single)
    assert np.all((batch[:, 2] >= -np.pi) & (batch[:, 2] < np.pi))


def test_odometry_models_broadcast_k_and_nk():
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.normal(size=(50, 2)), rng.uniform(-3, 3, 50)])
    for model, inc in [
        (DiffDriveOdometry(0.3), np.array([0.02, 0.01])),
        (TricycleOdometry(0.3), np.array([0.02, 0.2])),
        (TricycleOdometry(0.3, rear_steered=True), np.array([0.02, 0.2])),
        (AckermannOdometry(0.32), np.array([0.02, 0.018, -0.3])),
    ]:
        assert len(model.increment_names) == len(model.increment_kinds) == inc.size
        assert set(model.increment_kinds) <= {"distance", "angle"}
        same = model.propagate(poses, inc)
        rows = model.propagate(poses, np.tile(inc, (50, 1)))
        np.testing.assert_array_equal(same, rows)
        one = model.propagate(poses[7], inc)
        assert one.shape == (3,)
        np.testing.assert_allclose(one, same[7], rtol=0, atol=1e-15)
        with pytest.raises(ValueError, match="increments must have shape"):
            model.propagate(poses, np.zeros(inc.size + 1))


def test_odometry_model_rejects_bad_geometry():
    with pytest.raises(ValueError, match=r"wheel_base must be > 0 \[m\], got -0.3"):
        DiffDriveOdometry(-0.3)
    with pytest.raises(ValueError, match=r"axle_distance must be > 0 \[m\]"):
        TricycleOdometry(float("nan"))


@pytest.mark.parametrize("delta", np.linspace(-0.6, 0.6, 49))
def test_ackermann_wheel_angles_cot_relation(delta):
    l, d = 0.32, 0.26
    inner, outer = ackermann_wheel_angles(delta, l, d)
    if delta == 0.0:
        assert inner == 0.0 and outer == 0.0
        return
    assert np.sign(inner) == np.sign(outer) == np.sign(delta)
    assert abs(inner) > abs(delta) > abs(outer)
    # One common turning centre: cot|outer| - cot|inner| = d / l.
    assert 1 / math.tan(abs(outer)) - 1 / math.tan(abs(inner)) == pytest.approx(d / l, abs=1e-9)
    # The virtual wheel at the axle centre sits halfway: cot(delta) is the mean.
    mean_cot = 0.5 * (1 / math.tan(inner) + 1 / math.tan(outer))
    assert mean_cot == pytest.approx(1 / math.tan(delta), abs=1e-9)


def test_ackermann_wheel_angles_vectorised():
    deltas = np.linspace(-0.55, 0.55, 23)
    inner, outer = ackermann_wheel_angles(deltas, 0.32, 0.26)
    for k, dl in enumerate(deltas):
        i1, o1 = ackermann_wheel_angles(float(dl), 0.32, 0.26)
        assert inner[k] == pytest.approx(i1, abs=1e-15)
        assert outer[k] == pytest.approx(o1, abs=1e-15)


def test_wrap_angle_scalar_path_is_bit_identical_to_numpy() -> None:
    from mobrob_gym.angles import wrap_angle

    rng = np.random.default_rng(0)
    xs = np.concatenate([rng.uniform(-50, 50, 2000), [np.pi, -np.pi, 0.0, -0.0, 7 * np.pi]])
    arr = wrap_angle(xs)
    for x, want in zip(xs, arr, strict=True):
        got = wrap_angle(float(x))
        assert type(got) is float and got == want and np.signbit(got) == np.signbit(want)
        assert wrap_angle(np.float64(x)) == want
    assert wrap_angle(3) == wrap_angle(3.0) and isinstance(wrap_angle(np.int64(3)), float)


def test_propagate_fast_path_matches_the_formula() -> None:
    rng = np.random.default_rng(1)
    model = DiffDriveOdometry(0.3)
    poses = rng.normal(0, 3, (300, 3))
    inc = rng.normal(0, 0.05, (300, 2))
    got = model.propagate(poses, inc)
    theta = poses[:, 2] + (inc[:, 0] - inc[:, 1]) / 0.3
    fwd = 0.5 * (inc[:, 0] + inc[:, 1])
    assert np.array_equal(got[:, 0], poses[:, 0] + fwd * np.cos(theta))
    assert np.array_equal(got[:, 1], poses[:, 1] + fwd * np.sin(theta))
    assert np.array_equal(got[:, 2], (theta + np.pi) % (2 * np.pi) - np.pi)
    assert got.base is None or got.base is not poses  # a new array, input untouched
    assert np.array_equal(model.propagate(poses.tolist(), inc), got)  # lists still work


STOCK_MODELS = [
    DiffDriveOdometry(0.3),
    TricycleOdometry(0.5),
    TricycleOdometry(0.5, rear_steered=True),
    AckermannOdometry(0.6),
]


@pytest.mark.parametrize("model", STOCK_MODELS, ids=repr)
def test_compiled_propagate_is_the_models_own_step(model) -> None:
    """The stock models' ``propagate`` runs one compiled pass on (3,)/(k,) and (N, 3)/(N, k);
    it equals the model's numpy ``_step`` (bit for bit but Ackermann's tan, to 1e-15 m)."""
    rng = np.random.default_rng(2)
    k = model.n_increments
    poses = np.column_stack([rng.uniform(-5, 5, (50, 2)), rng.uniform(-math.pi, math.pi, 50)])
    inc = rng.normal(0.0, 0.05, (50, k))
    want = model._step(poses, *(inc[:, j] for j in range(k)))
    got = model.propagate(poses, inc)
    one = model.propagate(poses[7], inc[7])
    assert got.shape == (50, 3) and one.shape == (3,)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    np.testing.assert_allclose(one, want[7], rtol=0, atol=1e-15)
    if not isinstance(model, AckermannOdometry):
        assert np.array_equal(got, want) and np.array_equal(one, want[7])
    broadcast = model.propagate(poses, inc[0])  # (N, 3) with one (k,): the numpy path
    np.testing.assert_allclose(
        broadcast, model.propagate(poses, np.tile(inc[0], (50, 1))), atol=1e-15
    )


@pytest.mark.parametrize("model", STOCK_MODELS, ids=repr)
def test_propagate_noised_is_noise_then_the_models_own_step(model) -> None:
    """MCL's compiled motion update equals noising the increments and the model's numpy
    ``_step`` (bit for bit but Ackermann's tan)."""
    from mobrob_gym.localisation.base import kind_masks
    from mobrob_gym.world.kinematics import propagate_noised

    rng = np.random.default_rng(4)
    n, k = 300, model.n_increments
    p = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    dist, _ = kind_masks(model)
    rel, absolute = np.where(dist, 0.1, 0.0), np.where(dist, 0.002, 0.02)
    for u in (rng.normal(0, 0.05, k), np.zeros(k)):
        z = rng.standard_normal((n, k))
        inc = z * (np.abs(u) * rel + absolute) + u
        want = model._step(p, *(inc[:, j] for j in range(k)))
        got = np.empty((n, 3))
        propagate_noised(p, u, rel, absolute, z, *model.compiled_motion(), got)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
        if not isinstance(model, AckermannOdometry):
            assert np.array_equal(got, want)


def test_subclassed_models_keep_their_own_motion() -> None:
    class Skids(DiffDriveOdometry):
        def _step(self, poses, d_right, d_left):
            return super()._step(poses, 0.9 * d_right, 0.9 * d_left)

    assert Skids(0.3).compiled_motion() is None
    assert DiffDriveOdometry(0.3).compiled_motion() is not None
    p, u = np.zeros((4, 3)), np.full((4, 2), 0.1)
    assert np.allclose(Skids(0.3).propagate(p, u)[:, 0], 0.09)  # its own _step, not the kernel


@pytest.mark.parametrize("model", STOCK_MODELS, ids=repr)
def test_motion_from_origin_is_propagate_from_zero(model) -> None:
    """The env's speed and yaw rate: ``propagate(zeros(3), u)``'s x and heading, bit for bit
    (the same compiled motion); a subclassed model goes through its own ``propagate``."""
    rng = np.random.default_rng(9)
    for u in [*rng.normal(0.0, 0.05, (20, model.n_increments)), np.zeros(model.n_increments)]:
        full = model.propagate(np.zeros(3), u)
        assert model.motion_from_origin(u) == (full[0], full[2])
        assert all(type(v) is float for v in model.motion_from_origin(u))

    class Skids(DiffDriveOdometry):
        def _step(self, poses, d_right, d_left):
            return super()._step(poses, 0.9 * d_right, 0.9 * d_left)

    assert Skids(0.3).motion_from_origin(np.array([0.1, 0.1]))[0] == pytest.approx(0.09)

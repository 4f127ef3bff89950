"""The observation's compiled helpers against their numpy expressions."""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.envs.env_config import make_env_config
from mobrob_gym.envs.observation import ObservationLayout, scale_clip, to_body_frame


def _layout() -> ObservationLayout:
    return ObservationLayout(make_env_config().observation, max_speed=1.0, max_steering=None)


def test_encode_is_scale_then_clip_in_float32() -> None:
    layout = _layout()
    rng = np.random.default_rng(0)
    for _ in range(20):
        vals = rng.normal(0.0, 3.0, layout.size) * layout.scale
        vals[rng.integers(layout.size)] = np.nan
        want = np.clip(vals * layout.inv_scale, layout.low, layout.high).astype(np.float32)
        got = layout.encode(vals)
        assert got.dtype == np.float32 and np.array_equal(got, want, equal_nan=True)
    batch = rng.normal(size=(4, layout.size))  # the numpy path
    assert layout.encode(batch).shape == (4, layout.size)
    out = np.empty(layout.size, dtype=np.float32)
    scale_clip(np.full(layout.size, np.inf), layout.inv_scale, layout.low, layout.high, out)
    assert np.array_equal(out, layout.high)


def test_to_body_frame_rotates_into_the_robot_frame() -> None:
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(8, 2))
    x, y, th = 0.3, -1.2, 2.1
    c, s = math.cos(th), math.sin(th)
    out = np.full(20, 7.0)
    to_body_frame(pts, x, y, c, s, out)
    dx, dy = pts[:, 0] - x, pts[:, 1] - y
    assert np.array_equal(out[0:16:2], dx * c + s * dy)
    assert np.array_equal(out[1:16:2], dy * c - s * dx)
    assert np.all(out[16:] == 7.0)  # the rest untouched

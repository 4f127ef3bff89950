"""Batched robot-frame polyline geometry: arc length, interpolation, projection, curvature."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.geometry import LocalPath, curvature_ahead, interpolate, local_path, project


def _l_shape() -> LocalPath:
    # (0,0) -> (1,0) -> (1,1) -> (1,1) (a repeated end point, like an open path's end)
    pts = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0]]])
    return LocalPath(np.repeat(pts, 2, axis=0))


def test_arc_length_and_interpolation() -> None:
    path = _l_shape()
    np.testing.assert_allclose(path.s[0], [0.0, 1.0, 2.0, 2.0])
    point, heading = interpolate(path, np.array([0.5, 1.5]))
    np.testing.assert_allclose(point, [[0.5, 0.0], [1.0, 0.5]])
    np.testing.assert_allclose(heading, [0.0, np.pi / 2])
    # beyond the end: the end point, with the heading of the last real segment
    point, heading = interpolate(path, np.array([5.0, -1.0]))
    np.testing.assert_allclose(point, [[1.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(heading, [np.pi / 2, 0.0])


def test_projection_signed_offset() -> None:
    path = _l_shape()
    s, foot, offset = project(path, np.array([[0.3, 0.2], [1.2, 0.6]]))
    np.testing.assert_allclose(s, [0.3, 1.6])
    np.testing.assert_allclose(foot, [[0.3, 0.0], [1.0, 0.6]])
    np.testing.assert_allclose(offset, [0.2, -0.2])  # left of the first leg, right of the second


def test_local_path_foot_point_from_errors() -> None:
    # robot 0.3 m left of a path that runs at +0.4 rad relative to the robot
    cte, he = 0.3, 0.4
    ahead = np.array([[0.0, 0.0]]) + 0.0  # filled below
    t = np.array([np.cos(he), np.sin(he)])
    n = np.array([-np.sin(he), np.cos(he)])
    foot = -cte * n
    ahead = foot + np.outer(0.25 * np.arange(1, 5), t)
    fields = {
        "cross_track_error": np.array([cte]),
        "heading_error": np.array([he]),
        "path_ahead": ahead[None],
    }
    path = local_path(fields, behind=0.5)
    np.testing.assert_allclose(path.points[0, 1], foot, atol=1e-12)
    np.testing.assert_allclose(path.points[0, 0], foot - 0.5 * t, atol=1e-12)
    np.testing.assert_allclose(path.s[0, :2], [-0.5, 0.0], atol=1e-12)
    s, _, offset = project(path, np.zeros((1, 2)))
    np.testing.assert_allclose([s[0], offset[0]], [0.0, cte], atol=1e-12)


@pytest.mark.parametrize("radius", [0.5, 2.0])
def test_curvature_of_sampled_circle(radius: float) -> None:
    ang = np.arange(12) * 0.25 / radius
    pts = np.stack([radius * np.sin(ang), radius * (1 - np.cos(ang))], axis=-1)[None]
    path = LocalPath(pts)
    k = curvature_ahead(path, np.zeros(1), horizon=10.0)
    assert k[0] == pytest.approx(1.0 / radius, rel=0.02)
    straight = LocalPath(np.stack([np.arange(6.0), np.zeros(6)], axis=-1)[None])
    assert curvature_ahead(straight, np.zeros(1), 10.0)[0] == pytest.approx(0.0, abs=1e-12)

"""Linearisation of an odometry model ``pose' = f(pose, u)`` for the EKF and dead reckoning.

``propagate_jacobians(model, pose, u)`` returns ``pose'``, ``F = df/dpose`` (3, 3) and
``G = df/du`` (3, k), from ONE call of ``model.propagate`` on a stacked batch (central finite
differences; heading differences are wrapped).

``analytic_pose=True`` takes ``F`` in closed form instead. Every seed model (differential
drive, tricycle, Ackermann) moves the robot by a displacement fixed in the robot frame, so
``x' = x + R(theta) d(u)`` and ``theta' = theta + phi(u)``, which gives exactly::

    F = [[1, 0, -(y' - y)],
         [0, 1,  (x' - x)],
         [0, 0,  1       ]]

(tested against the numeric one for each model). ``G`` is always numeric: it depends on the
model's equations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle

__all__ = ["pose_jacobian_analytic", "propagate_jacobians"]


def pose_jacobian_analytic(pose: np.ndarray, new_pose: np.ndarray) -> np.ndarray:
    """Closed-form ``df/dpose`` (3, 3) of a frame-invariant odometry model (module doc)."""
    f = np.eye(3)
    f[0, 2] = -(new_pose[1] - pose[1])
    f[1, 2] = new_pose[0] - pose[0]
    return f


def propagate_jacobians(
    model: Any,
    pose: np.ndarray,
    increments: np.ndarray,
    *,
    step: float = 1e-6,
    analytic_pose: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(pose', F (3, 3), G (3, k))`` of ``model.propagate`` at ``(pose, increments)``."""
    pose = np.asarray(pose, dtype=np.float64)
    u = np.asarray(increments, dtype=np.float64).reshape(-1)
    k = u.size
    n_pose = 0 if analytic_pose else 3
    rows = 1 + 2 * n_pose + 2 * k
    poses = np.broadcast_to(pose, (rows, 3)).copy()
    incs = np.broadcast_to(u, (rows, k)).copy()
    eye_p, eye_u = np.eye(3) * step, np.eye(k) * step
    if n_pose:
        poses[1:4] += eye_p
        poses[4:7] -= eye_p
    j = 1 + 2 * n_pose
    incs[j : j + k] += eye_u
    incs[j + k : j + 2 * k] -= eye_u
    out = np.asarray(model.propagate(poses, incs), dtype=np.float64)
    new_pose = out[0].copy()
    new_pose[2] = wrap_angle(new_pose[2])

    def central(plus: np.ndarray, minus: np.ndarray) -> np.ndarray:
        diff = plus - minus
        diff[:, 2] = wrap_angle(diff[:, 2])
        return diff.T / (2.0 * step)

    if analytic_pose:
        f = pose_jacobian_analytic(pose, out[0])
    else:
        f = central(out[1:4], out[4:7])
    g = central(out[j : j + k], out[j + k : j + 2 * k])
    return new_pose, f, g

"""The reward: computed from the TRUE pose (the policy never sees it), one term per behaviour.

Per control step, with true path progress ``ds`` [m], true cross-track error ``e`` [m], true
heading error ``psi`` [rad], action ``a`` and previous action ``a_prev``::

    progress   = w_progress * ds * band(e)   (band(e) = max(0, 1 - |e| / progress_band) when
                                            ds > 0 and progress_band > 0, else 1)
    cross_track = -w_cross_track * e**2
    heading    = -w_heading * psi**2
    effort     = -w_effort * |a|**2
    jerk       = -w_jerk * |a - a_prev|**2
    time       = -w_time
    collision  = -w_collision          (on a step with a wall contact)
    lost       = -w_lost               (on the step that leaves the corridor / loses the belief)
    success    = +w_success            (on the step that completes the path)

The terms are reported in ``info["reward_terms"]``; their sum is the reward.

``progress_band`` [m] makes progress pay in full only on the path: it shrinks linearly with the
cross-track error and is worth nothing at ``|e| >= progress_band``. Near the path its slope
(``w_progress ds / progress_band`` per metre of error) is what rewards centimetre precision; the
quadratic ``cross_track`` term alone is nearly flat there. Being bounded below by zero, it never
makes ending the episode early (``lost``) look better than driving on. Going backwards costs the
full ``w_progress |ds|`` wherever the robot is.

What the weights make a learner do (measured while tuning them, issue 7): a term paid per
metre (``progress``) is neutral to speed, and every per-step cost (``cross_track``, ``time``)
favours finishing sooner, so a learner drives about as fast as the vehicle allows; and a fast
robot's belief, hence its true cross-track error, is worse (MCL's error roughly doubles from
0.5 to 1 m/s). A narrower ``progress_band`` (0.04-0.1 m) or ``w_time = 0`` did not slow it
down within 600k steps; a per-step reward for staying on the path would, but it also pays for
creeping, which is why there is none.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from mobrob_gym.config import check_nonneg

__all__ = ["REWARD_TERMS", "RewardConfig", "compute_reward"]

REWARD_TERMS = (
    "progress",
    "cross_track",
    "heading",
    "effort",
    "jerk",
    "time",
    "collision",
    "lost",
    "success",
)


@dataclass(frozen=True)
class RewardConfig:
    """Reward weights (all >= 0; the sign is part of each term's definition)."""

    w_progress: float = 10.0  # per metre of true progress along the path [1/m]
    progress_band: float = 0.25  # progress pays nothing at this cross-track error; 0: off [m]
    w_cross_track: float = 20.0  # per squared metre of cross-track error [1/m^2]
    w_heading: float = 0.1  # per squared radian of heading error [1/rad^2]
    w_effort: float = 0.01  # per squared unit of action [-]
    w_jerk: float = 0.05  # per squared unit of action change [-]
    w_time: float = 0.1  # per control step: standing still is not a way out [-]
    w_collision: float = 20.0  # per step with a collision [-]
    w_lost: float = 20.0  # on leaving the corridor or losing the belief [-]
    w_success: float = 20.0  # on completing the path [-]

    def __post_init__(self) -> None:
        for f in fields(self):
            check_nonneg(f"reward.{f.name}", getattr(self, f.name))


def compute_reward(
    cfg: RewardConfig,
    progress_delta: float,
    cross_track: float,
    heading_error: float,
    action: tuple[float, float],
    prev_action: tuple[float, float],
    collision: bool,
    lost: bool,
    success: bool,
) -> tuple[float, dict[str, float]]:
    """The reward and its terms for one control step (see the module docstring)."""
    a0, a1 = action
    d0, d1 = a0 - prev_action[0], a1 - prev_action[1]
    band = cfg.progress_band
    if band > 0.0 and progress_delta > 0.0:
        scale = 1.0 - abs(cross_track) / band
        progress = cfg.w_progress * progress_delta * (scale if scale > 0.0 else 0.0)
    else:
        progress = cfg.w_progress * progress_delta
    terms = {
        "progress": progress,
        "cross_track": -cfg.w_cross_track * cross_track * cross_track,
        "heading": -cfg.w_heading * heading_error * heading_error,
        "effort": -cfg.w_effort * (a0 * a0 + a1 * a1),
        "jerk": -cfg.w_jerk * (d0 * d0 + d1 * d1),
        "time": -cfg.w_time,
        "collision": -cfg.w_collision if collision else 0.0,
        "lost": -cfg.w_lost if lost else 0.0,
        "success": cfg.w_success if success else 0.0,
    }
    return float(sum(terms.values())), terms

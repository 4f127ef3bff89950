"""The reward terms (mobrob_gym.envs.reward)."""

from __future__ import annotations

import pytest

from mobrob_gym.envs.reward import REWARD_TERMS, RewardConfig, compute_reward


def _terms(cfg: RewardConfig, ds: float, e: float, **kw) -> dict[str, float]:
    args = dict(heading_error=0.0, action=(0.5, 0.0), prev_action=(0.5, 0.0), collision=False,
                lost=False, success=False)  # fmt: skip
    args.update(kw)
    reward, terms = compute_reward(cfg, ds, e, **args)
    assert set(terms) == set(REWARD_TERMS)
    assert reward == pytest.approx(sum(terms.values()))
    return terms


def test_progress_pays_in_full_on_the_path_and_nothing_outside_the_band() -> None:
    cfg = RewardConfig(w_progress=10.0, progress_band=0.25)
    assert _terms(cfg, 0.05, 0.0)["progress"] == pytest.approx(0.5)
    assert _terms(cfg, 0.05, 0.1)["progress"] == pytest.approx(0.5 * 0.6)
    assert _terms(cfg, 0.05, -0.1)["progress"] == pytest.approx(0.5 * 0.6)  # either side
    assert _terms(cfg, 0.05, 0.25)["progress"] == 0.0
    assert _terms(cfg, 0.05, 0.4)["progress"] == 0.0  # never negative for forward motion
    # backwards costs in full wherever the robot is
    assert _terms(cfg, -0.05, 0.2)["progress"] == pytest.approx(-0.5)
    # precision pays: 1 cm closer is worth w_progress ds / band per cm more
    near, far = _terms(cfg, 0.05, 0.01)["progress"], _terms(cfg, 0.05, 0.02)["progress"]
    assert near - far == pytest.approx(0.5 * 0.01 / 0.25)


def test_progress_band_off_and_the_other_terms() -> None:
    cfg = RewardConfig(progress_band=0.0, w_cross_track=20.0, w_time=0.1, w_collision=20.0)
    t = _terms(cfg, 0.05, 0.3, collision=True, lost=True)
    assert t["progress"] == pytest.approx(0.5)
    assert t["cross_track"] == pytest.approx(-20.0 * 0.09)
    assert t["time"] == -0.1 and t["collision"] == -20.0 and t["lost"] == -cfg.w_lost
    assert _terms(cfg, 0.0, 0.0, success=True)["success"] == cfg.w_success
    jerk = _terms(cfg, 0.0, 0.0, action=(1.0, 0.0), prev_action=(0.0, 0.0))["jerk"]
    assert jerk == pytest.approx(-cfg.w_jerk)


def test_negative_weights_are_refused() -> None:
    with pytest.raises(ValueError, match="progress_band"):
        RewardConfig(progress_band=-0.1)

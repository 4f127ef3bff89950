"""agents.targets: the #15 verdict read off a leaderboard's per-cell CSVs, one localiser."""

from __future__ import annotations

import pytest

from agents.errors import UsageError
from agents.targets import agent_metrics, check_targets, main

HEADER = "agent,cell,n_episodes,success_rate,cross_track_rms,mean_episode_time,collision_rate,mean_return,localisation_rmse\n"  # noqa: E501


def _write(tmp_path, name, rows):
    (tmp_path / "results").mkdir(exist_ok=True)
    lines = [f"{name},{cell},{n},{s},0.1,20.0,{c},{r},0.0" for cell, n, s, c, r in rows]
    (tmp_path / "results" / f"{name.replace(':', '_').replace('/', '_')}.csv").write_text(
        HEADER + "\n".join(lines)
    )


@pytest.fixture
def report(tmp_path):
    # the oracle cells are perfect for everyone: the verdict must not count them
    _write(tmp_path, "pid", [("a/d/oracle", 5, 1.0, 0.0, 99.0), ("a/d/mcl", 5, 1.0, 0.0, 80.0),
                              ("b/d/mcl", 5, 0.8, 0.2, 60.0)])  # fmt: skip
    _write(
        tmp_path, "pid:untuned", [("a/d/mcl", 5, 1.0, 0.0, 95.0), ("b/d/mcl", 5, 1.0, 0.0, 95.0)]
    )
    _write(tmp_path, "ppo:m/best_model", [("a/d/oracle", 5, 1.0, 0.0, 200.0),
                                          ("a/d/mcl", 5, 1.0, 0.0, 90.0),
                                          ("b/d/mcl", 15, 0.8, 0.2, 60.0)])  # fmt: skip
    return tmp_path


def test_metrics_weight_cells_by_episodes_under_one_localiser(report) -> None:
    by = {m.agent: m for m in agent_metrics(report, "mcl")}
    ppo = by["ppo:m/best_model"]
    assert ppo.episodes == 20
    assert ppo.success_rate == pytest.approx((5 * 1.0 + 15 * 0.8) / 20)  # 0.85
    assert ppo.mean_return == pytest.approx((5 * 90 + 15 * 60) / 20)  # 67.5
    assert by["pid"].success_rate == pytest.approx(0.9)
    assert agent_metrics(report, "oracle")[0].episodes == 5


def test_verdict_compares_with_the_right_baselines(report) -> None:
    (v,) = check_targets(agent_metrics(report, "mcl"))
    assert v.best_tuned_return == pytest.approx(70.0)  # pid; the untuned 95 does not count
    assert v.best_baseline_success == pytest.approx(1.0)  # pid:untuned counts here
    assert (v.min_baseline_collisions, v.max_baseline_collisions) == pytest.approx((0.0, 0.1))
    assert not v.return_met and not v.success_met  # 67.5 < 70; 0.85 < 0.95
    assert not v.collisions_met_lenient  # 0.15 > 0.1
    (o,) = check_targets(agent_metrics(report, "oracle"))
    assert o.return_met and o.success_met and o.collisions_met_strict


def test_errors_name_the_fix(tmp_path, report, capsys) -> None:
    with pytest.raises(UsageError, match="run the leaderboard first"):
        agent_metrics(tmp_path / "nothing")
    with pytest.raises(UsageError, match="localiser 'ekf'"):
        agent_metrics(report, "ekf")
    main([str(report)])
    assert "**not met**" in capsys.readouterr().out

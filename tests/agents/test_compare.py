"""compare: the leaderboard order and the report folder (plots, LEADERBOARD.md, GIFs)."""

from __future__ import annotations

import json

import imageio.v3 as iio

from agents.cli import main
from agents.compare import sort_key
from agents.suite import repo_root

SUITE = str(repo_root() / "configs" / "benchmark" / "tiny.yaml")
SUITE_V0 = str(repo_root() / "configs" / "benchmark" / "tiny_v0.yaml")  # the tiny run is v0


def test_sort_key_orders_success_then_cross_track():
    a = {"success_rate": 1.0, "cross_track_rms": 0.3, "mean_episode_time": 9.0}
    b = {"success_rate": 1.0, "cross_track_rms": 0.1, "mean_episode_time": 9.0}
    c = {"success_rate": 0.5, "cross_track_rms": 0.01, "mean_episode_time": 1.0}
    d = {"success_rate": 0.5, "cross_track_rms": float("nan"), "mean_episode_time": 1.0}
    assert sorted([c, d, a, b], key=sort_key) == [b, a, c, d]


def test_compare_writes_the_report(tiny_run, tmp_path):
    rc = main(
        [
            "compare",
            "--agents",
            "pid",
            "stanley",
            str(tiny_run / "best_model.zip"),
            "--suite",
            SUITE_V0,
            "--episodes",
            "1",
            "--reports-dir",
            str(tmp_path),
            "--name",
            "r",
            "--max-episode-steps",
            "40",
        ]
    )
    assert rc == 0
    out = tmp_path / "r"
    board = json.loads((out / "leaderboard.json").read_text())
    assert {row["agent"] for row in board} == {"pid", "stanley", "ppo:tiny/best_model"}
    assert [row["rank"] for row in board] == [1, 2, 3]
    keys = [(-r["success_rate"], r["cross_track_rms"]) for r in board]
    assert keys == sorted(keys)
    md = (out / "LEADERBOARD.md").read_text()
    assert "| 1 |" in md and "learning_curve_tiny.png" in md
    for name in (
        "success_rate.png",
        "trajectories_s_curve_differential_mcl.png",
        "cross_track_s_curve_differential_mcl.png",
        "learning_curve_tiny.png",
    ):
        assert (out / name).stat().st_size > 1000, name
    for gif in ("best_ppo.gif", "best_baseline.gif"):
        frames = iio.imread(out / gif, index=None)
        assert frames.ndim == 4 and frames.shape[0] > 2
    assert (out / "results" / "pid.json").is_file()


def test_video_command(tmp_path):
    out = tmp_path / "pid.gif"
    rc = main(
        [
            "video",
            "--agent",
            "pid",
            "--track",
            "s_curve",
            "--out",
            str(out),
            "--max-steps",
            "20",
            "--every",
            "4",
            "--size",
            "128",
        ]
    )
    assert rc == 0
    frames = iio.imread(out, index=None)
    assert frames.shape[0] == 6 and frames.shape[1:3] == (128, 128)


def test_compare_columns_per_localiser_with_tuned_and_untuned(tmp_path):
    from agents.compare import by_localiser, compare
    from agents.suite import load_suite

    suite = load_suite(SUITE).replace(
        env_id="mobrob_gym/PathFollow-v1", localisers=("oracle", "mcl"), episodes=2,
        max_episode_steps=60,
    )  # fmt: skip
    out = compare(["pid", "pid:untuned"], suite, tmp_path / "r", video=False)
    board = json.loads((tmp_path / "r" / "leaderboard.json").read_text())
    assert {row["agent"] for row in board} == {"pid", "pid:untuned"}
    for row, result in zip(board, out.results, strict=True):
        for loc in ("oracle", "mcl"):
            eps = [e for e in result.episodes if e.localiser == loc]
            assert len(eps) == 2
            assert row[f"success_rate@{loc}"] == sum(e.success for e in eps) / 2
            assert row[f"cross_track_rms@{loc}"] == sum(e.cross_track_rms for e in eps) / 2
        # equal episodes per localiser: the overall figure is their mean
        mean = (row["cross_track_rms@oracle"] + row["cross_track_rms@mcl"]) / 2
        assert abs(row["cross_track_rms"] - mean) < 1e-12
    md = (tmp_path / "r" / "LEADERBOARD.md").read_text()
    head = next(line for line in md.splitlines() if line.startswith("| Rank |"))
    for col in ("Success (oracle)", "XTE (oracle) [m]", "Success (mcl)", "XTE (mcl) [m]"):
        assert col in head
    row_line = next(line for line in md.splitlines() if line.startswith("| 1 |"))
    assert row_line.count("|") == head.count("|")
    one = load_suite(SUITE).replace(episodes=1, max_episode_steps=20)
    assert by_localiser(compare(["pid"], one, tmp_path / "s", video=False).results[0]) == {}

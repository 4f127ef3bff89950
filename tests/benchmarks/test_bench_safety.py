"""benchmarks/bench_safety.py: the variants parse or fail naming the field, and a variant
reaches the follower's own safety stop (the rest of its params kept)."""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import pytest

import mobrob_gym  # noqa: F401  (registers the ids)
from benchmarks.bench_safety import VariantAgent, main, measure, parse_variant, table


def test_variants_parse_and_bad_ones_name_the_field():
    assert parse_variant("plain") == {}
    assert parse_variant("margin=0.2") == {"margin": 0.2}
    assert parse_variant("hold_dropped=false,margin=0.15") == {
        "hold_dropped": False,
        "margin": 0.15,
    }
    assert parse_variant("min_points=2") == {"min_points": 2}
    with pytest.raises(
        ValueError, match=r"unknown config key variant\.'marg'.*did you mean 'margin'"
    ):
        parse_variant("marg=0.2")
    with pytest.raises(ValueError, match="is not key=value"):
        parse_variant("margin")
    with pytest.raises(ValueError, match="margin"):
        parse_variant("margin=-1")
    with pytest.raises(ValueError, match=r"variant\.margin must be a number, got True"):
        parse_variant("margin=true")
    with pytest.raises(ValueError, match=r"variant\.min_points must be an integer"):
        parse_variant("min_points=2.5")
    with pytest.raises(ValueError, match=r"variant\.hold_dropped must be true/false"):
        parse_variant("hold_dropped=1")


def test_a_variant_changes_only_the_followers_safety_stop():
    env = gym.make("mobrob_gym/PathFollowTricycleFront-v1", disable_env_checker=True)
    try:
        own = VariantAgent("pid", {}).policy_for(env)
        wide = VariantAgent("pid", {"margin": 0.25, "min_points": 2}).policy_for(env)
    finally:
        env.close()
    assert own.safety.params.margin == 0.2 and wide.safety.params.margin == 0.25
    assert wide.safety.params.min_points == 2 and wide.safety.active
    assert wide.safety.half_width == pytest.approx(own.safety.half_width + 0.05)
    assert wide.safety.params.hold_dropped == own.safety.params.hold_dropped
    assert wide.params.safety == wide.safety.params  # the params say what the stop runs
    assert dataclasses.replace(wide.params, safety=own.params.safety) == own.params  # the rest kept
    row = {"vehicle": "ackermann", "follower": "pid", "variant": "margin=0.2", "episodes": 40,
           "success": 39, "collisions": 1, "person_collisions": 1, "stalls": 0,
           "mean_time": 25.04}  # fmt: skip
    assert (
        table([row]).splitlines()[-1]
        == "| ackermann | pid | margin=0.2 | 39 / 40 | 1 (1) | 0 | 25.0 |"
    )


def test_a_row_counts_the_episodes_and_bad_arguments_fail_before_any_episode(capsys, tmp_path):
    row = measure("tricycle_front", "pid", "margin=0.2", 1, max_episode_steps=20)
    assert row["episodes"] == 4  # 2 validation tracks x oracle, MCL x 1 episode
    assert row["success"] == 0 and row["stalls"] == 4  # 20 steps: the time limit, every one
    for argv, expected in (
        (["--variants", "marg=1"], "unknown config key variant.'marg'"),
        (["--json", str(tmp_path)], "is a folder"),
        (["--json", str(tmp_path / "no" / "x.json")], "does not exist"),
    ):
        with pytest.raises(SystemExit):
            main(argv)
        assert expected in capsys.readouterr().err


def test_a_follower_that_cannot_drive_the_vehicle_is_skipped_with_a_note(capsys, tmp_path):
    out = tmp_path / "rows.json"
    main(["--vehicles", "tricycle_rear", "--followers", "stop_turn_go", "--variants", "plain",
          "--json", str(out)])  # fmt: skip
    assert "stop_turn_go cannot drive the tricycle_rear vehicle: skipped" in capsys.readouterr().out
    assert json.loads(out.read_text())["rows"] == []

"""benchmarks.trace_stalls: what stands in the safety-stop zone when a follower's episode ended."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repo root: `benchmarks`

from benchmarks.trace_stalls import classify, failures
from mobrob_gym.world.people import BESIDE, WANDER


def _people(xy, v=None, modes=None, s=None):
    """classify's people arguments: discs of 0.2 m at ``xy``, standing unless ``v``."""
    n = len(xy)
    return {
        "positions": np.array(xy, float),
        "velocities": np.zeros((n, 2)) if v is None else np.array(v, float),
        "radii": np.full(n, 0.2),
        "modes": np.array(modes if modes is not None else [WANDER] * n),
        "lane_s": np.array(s if s is not None else [5.0] * n, float),
        "lane_length": 10.0,
    }


def test_a_person_in_the_zone_by_kind_and_motion():
    pose = (1.0, 2.0, math.pi / 2)  # facing +y: "ahead" is +y, "left" is -x
    # 0.5 m ahead, 0.5 m to the left: the disc's edge 0.3 m from the heading line
    inside = _people([(0.5, 2.5)])
    assert classify(pose, **inside, half_width=0.4) == "wanderer, standing"
    assert classify(pose, **inside, half_width=0.29) == "nothing near"  # edge outside the zone
    walking = _people([(0.5, 2.5)], v=[(0.0, 1.0)])
    assert classify(pose, **walking, half_width=0.4) == "wanderer, walking"
    beside = _people([(0.5, 2.5)], modes=[BESIDE])
    assert classify(pose, **beside, half_width=0.4) == "beside-walker, standing"
    at_end = _people([(0.5, 2.5)], modes=[BESIDE], s=[9.97])
    assert classify(pose, **at_end, half_width=0.4) == "beside-walker at its lane's end"
    behind = _people([(1.0, 1.0)])  # 1 m behind: not in the way
    assert classify(pose, **behind, half_width=0.4) == "nothing near"
    # the first person in the zone is the one reported
    two = _people([(5.0, 5.0), (1.0, 3.0)], modes=[WANDER, BESIDE])
    assert classify(pose, **two, half_width=0.4) == "beside-walker, standing"


def test_failures_are_the_followers_unsuccessful_episodes_without_a_collision(tmp_path):
    ep = {"cell": "hairpin/ackermann/mcl", "track": "hairpin", "localiser": "mcl", "seed": 7,
          "steps": 500, "final_progress": 0.96}  # fmt: skip
    doc = {"agent": "pid", "episodes": [
        {**ep, "success": True, "collision": False},
        {**ep, "success": False, "collision": True},
        {**ep, "success": False, "collision": False, "seed": 8}]}  # fmt: skip
    path = tmp_path / "pid.json"
    path.write_text(json.dumps(doc))
    (only,) = failures(path)
    assert only["agent"] == "pid" and only["seed"] == 8
    path.write_text(json.dumps({**doc, "agent": "ppo:ppo_ackermann-v1/best_model"}))
    assert failures(path) == []  # PPO rows are not replayed here


def test_a_replay_is_the_recorded_episode_step_for_step():
    """A genuine record (mobrob eval's, one hairpin episode of pid on v1 under the oracle)
    replays to the same step count; a what-if world is reported with its own ending."""
    from agents.evaluate import _record_dict, evaluate
    from agents.policies import load_agent
    from agents.suite import load_suite
    from benchmarks.trace_stalls import replay

    suite = load_suite("configs/benchmark/default.yaml").replace(
        tracks=("hairpin",), localisers=("oracle",), episodes=1
    )
    (rec,) = evaluate(load_agent("pid"), suite, record="none").episodes
    row = replay("mobrob_gym/PathFollow-v1", {**_record_dict(rec), "agent": "pid"})
    assert row["same"] and row["replayed_steps"] == rec.steps
    assert rec.success and row["end"] == "success"  # pid completes this hairpin episode
    assert row["replayed_progress"] == rec.final_progress
    short = replay("mobrob_gym/PathFollow-v1", {**_record_dict(rec), "agent": "pid"},
                   {"episode": {"time_limit": 2.0}})  # fmt: skip
    assert short["end"] == "time limit" and short["replayed_steps"] == 40 and not short["same"]

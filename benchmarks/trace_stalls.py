"""What stood in front of a follower when its leaderboard episode ended without success.

A leaderboard (``scripts/leaderboard_v1.sh``) keeps every episode's record in
``reports/v1_<vehicle>/results/<agent>.json`` (``success``, ``collision``, ``steps``,
``final_progress``), not why it ended. This replays each follower's episode that ended
without success or collision on the board's v1 id, the same track, localiser and seed, says
how it ended (``time limit``; ``stalled``: the stall clock, 10 s without progress; ``lost``:
off the corridor; in a what-if world also ``success`` or ``collision``) and what is in the
follower's safety-stop zone at the last step (:func:`classify`; the zone taken straight ahead,
the stop's half-width either side, not along the commanded arc): a person (beside-walker at
its lane's end, beside-walker, wanderer; standing or walking) or nothing. The replay is
checked against the record (the same step count)::

    python -m benchmarks.trace_stalls                          # the four v1 boards in reports/
    python -m benchmarks.trace_stalls --vehicles ackermann --json stalls.json
    python -m benchmarks.trace_stalls --env-kwargs '{"episode": {"stall_time": 60}}'  # what if

With ``--env-kwargs`` the episodes run in a changed world (``gym.make`` keywords), so they
differ from the records from the first step the change touches: a "what if" (does the robot
get through when the stall clock runs longer than the 50-s episode?), each reported with its
new ending (``success`` among them).

PPO rows are left out (their stop is the same, but replaying them needs the model's
observation pipeline; ``mobrob eval`` on the cell is the way for them).
"""

from __future__ import annotations

import argparse
import collections
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mobrob_gym.envs import V1_VEHICLE_ENV_IDS
from mobrob_gym.world.people import BESIDE  # the walking mode of a beside-walker

AHEAD = (-0.2, 1.2)  # [m] the span ahead of the reference point searched for a person
END_TOLERANCE = 0.05  # [m] a beside-walker this close to its lane's end is "at its end"


def classify(
    pose: Sequence[float],
    positions: np.ndarray,
    velocities: np.ndarray,
    radii: np.ndarray,
    modes: np.ndarray,
    lane_s: np.ndarray,
    lane_length: float,
    half_width: float,
) -> str:
    """The first person whose disc reaches into the zone ``half_width`` [m] either side of the
    robot's heading line, between ``AHEAD`` [m] of its reference point ``pose`` (x [m], y [m],
    theta [rad]), as a label: ``"beside-walker at its lane's end"`` (a beside-walker within
    ``END_TOLERANCE`` of either end of its lane, ``lane_s`` [m] of ``lane_length`` [m], where
    the lane ends: ``People.lane_end``), else
    ``"beside-walker, standing"`` / ``"..., walking"`` or ``"wanderer, standing"`` / ``"...,
    walking"`` (standing: zero velocity); ``"nothing near"`` if no disc is there."""
    x, y, th = (float(v) for v in pose[:3])
    c, s = math.cos(th), math.sin(th)
    for i in range(len(positions)):
        dx, dy = positions[i, 0] - x, positions[i, 1] - y
        ahead, lateral = dx * c + dy * s, -dx * s + dy * c
        if not (AHEAD[0] < ahead < AHEAD[1] and abs(lateral) - radii[i] < half_width):
            continue
        if modes[i] == BESIDE and min(lane_s[i], lane_length - lane_s[i]) < END_TOLERANCE:
            return "beside-walker at its lane's end"
        kind = "beside-walker" if modes[i] == BESIDE else "wanderer"
        moving = math.hypot(velocities[i, 0], velocities[i, 1]) > 1e-6
        return f"{kind}, {'walking' if moving else 'standing'}"
    return "nothing near"


def failures(results: Path) -> list[dict[str, Any]]:
    """The follower episodes of one ``results/<agent>.json`` that ended without success or
    collision, each with its ``agent`` (PPO files give none)."""
    doc = json.loads(results.read_text())
    agent = str(doc["agent"])
    if agent.startswith("ppo:"):
        return []
    return [{"agent": agent, **e} for e in doc["episodes"]
            if not e["success"] and not e["collision"]]  # fmt: skip


def replay(
    env_id: str, record: dict[str, Any], env_kwargs: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Run ``record``'s episode again (its agent, track, localiser, seed; ``env_kwargs`` on top)
    and classify the end."""
    import gymnasium as gym

    from baselines import make_controller

    kwargs = {**(env_kwargs or {}), "track": record["track"], "localiser": record["localiser"]}
    env = gym.make(env_id, **kwargs)
    try:
        ctrl = make_controller(record["agent"], env.unwrapped)
        obs, _ = env.reset(seed=int(record["seed"]))
        steps = 0
        while True:
            obs, _, term, trunc, info = env.step(ctrl.predict(obs)[0])
            steps += 1
            if term or trunc:
                break
        pp = env.unwrapped.episode_view.world.people  # the live world, read after the end
        what = "no people" if pp is None else classify(
            info["true_pose"], pp.positions, pp.velocities, pp.radii, pp.modes, pp.s,
            pp.lane_end, ctrl.safety.half_width)  # fmt: skip
        success = bool(info.get("is_success"))
        end = ("success" if success else "collision" if info.get("collision")
               else "stalled" if info.get("stalled") else "lost" if info.get("lost")
               else "time limit" if trunc else "other")  # fmt: skip
    finally:
        env.close()
    return {**record, "replayed_steps": steps, "same": steps == record["steps"], "end": end,
            "replayed_progress": float(info["progress"]), "in_the_zone": what}  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reports", default="reports", help="folder of the v1_<vehicle> boards")
    ap.add_argument("--vehicles", nargs="+", default=sorted(V1_VEHICLE_ENV_IDS),
                    choices=sorted(V1_VEHICLE_ENV_IDS))  # fmt: skip
    ap.add_argument("--env-kwargs", type=json.loads, default=None,
                    help="gym.make keywords on top of the record's, as JSON: a what-if world, "
                    "e.g. '{\"episode\": {\"stall_time\": 60}}'")  # fmt: skip
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args(argv)
    rows, missing = [], []
    for vehicle in args.vehicles:
        folder = Path(args.reports) / f"v1_{vehicle}" / "results"
        if not folder.is_dir():
            missing.append(str(folder))
            continue
        for results in sorted(folder.glob("*.json")):
            for record in failures(results):
                row = replay(V1_VEHICLE_ENV_IDS[vehicle], record, args.env_kwargs)
                rows.append({"vehicle": vehicle, **row})
                note = "" if row["same"] or args.env_kwargs else " (the replay differs!)"
                print(f"{vehicle} {row['agent']} {row['cell']} {row['seed']}: {row['end']} at "
                      f"{row['replayed_progress']:.3f} of the track after {row['replayed_steps']}"
                      f" steps, {row['in_the_zone']}{note}")  # fmt: skip
    if missing:
        ap.error(f"no leaderboard results in {', '.join(missing)}: run scripts/leaderboard_v1.sh "
                 "first, or pass --reports")  # fmt: skip
    tally = collections.Counter((r["end"], r["in_the_zone"]) for r in rows)
    print(f"\n{len(rows)} failures, {sum(r['same'] for r in rows)} replayed step for step:")
    for (end, what), n in tally.most_common():
        print(f"  {n:3d}  {end}, {what}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The followers' safety stop, variant by variant, on the validation tracks: collisions and stalls.

Each tuned follower (its ``configs/baselines/<vehicle>.yaml`` parameters) runs the
validation suite (``configs/benchmark/validation.yaml``, never the benchmark's tracks) on a
vehicle's v1 id, under the oracle and MCL, once with each variant of its safety stop
(:class:`baselines.safety.SafetyStopParams` fields replaced; ``plain`` is the follower's
own), or in a changed world (``--env-kwargs``). Per row, out of the episodes: successes,
collisions (walls and people), person collisions, and stalls (neither success nor collision:
the time limit, or lost; an episode may touch a person and still succeed). The episodes are
the same for every variant up to the first step where the stop acts differently::

    python -m benchmarks.bench_safety                                  # front tricycle, Ackermann
    python -m benchmarks.bench_safety --quick                          # front tricycle, 2 a cell
    python -m benchmarks.bench_safety --vehicles tricycle_front --episodes 10 \\
        --variants plain margin=0.1 --followers pid pure_pursuit stanley

``--env-kwargs`` changes the world (e.g. people who keep farther from the robot:
``--variants plain --env-kwargs '{"world": {"people": {"keep_clear": 1.2}}}'``).

A variant is ``plain`` or ``key=value[,key=value]`` of the params (``margin=0.2``,
``margin=0.15,min_points=2``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from agents.cli_args import check_output
from agents.errors import UsageError
from agents.evaluate import evaluate
from agents.policies import BaselineAgent
from agents.suite import load_suite, with_env_id
from baselines import applies_to
from baselines.safety import SafetyStop, SafetyStopParams
from mobrob_gym.config import from_mapping
from mobrob_gym.envs import V1_VEHICLE_ENV_IDS
from mobrob_gym.world import make_vehicle


def parse_variant(text: str) -> dict[str, Any]:
    """``plain`` -> {}, ``k=v,k=v`` -> the fields, each value a YAML scalar (``true``, ``2``,
    ``0.2``), checked as the params' config is (:func:`mobrob_gym.config.from_mapping`): an
    unknown field, a value of the wrong type or out of range raises ``ValueError`` naming it."""
    if text == "plain":
        return {}
    out: dict[str, Any] = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"variant {text!r}: {item!r} is not key=value (or plain)")
        out[key.strip()] = yaml.safe_load(value)
    from_mapping(SafetyStopParams, out, where="variant")
    return out


class VariantAgent(BaselineAgent):
    """A tuned follower whose safety stop has ``changes`` applied to its own params."""

    def __init__(self, name: str, changes: dict[str, Any]) -> None:
        super().__init__(name)
        self.changes = changes

    def policy_for(self, env: Any) -> Any:
        ctrl = super().policy_for(env)
        params = dataclasses.replace(ctrl.params.safety, **self.changes)
        ctrl.params = dataclasses.replace(ctrl.params, safety=params)  # as the stop it runs
        ctrl.safety = SafetyStop(params, ctrl.vehicle, ctrl.layout)
        return ctrl


def measure(
    vehicle: str,
    follower: str,
    variant: str,
    episodes: int,
    env_kwargs: dict | None = None,
    max_episode_steps: int | None = None,
) -> dict[str, Any]:
    """One row: the follower with the variant on the vehicle's validation cells (the env
    made with ``env_kwargs`` on top of the suite's, e.g. a world's people; the episodes cut
    at ``max_episode_steps``, None: the suite's limit)."""
    suite = load_suite("configs/benchmark/validation.yaml")
    suite = suite.replace(
        episodes=episodes, localisers=["oracle", "mcl"], max_episode_steps=max_episode_steps
    )
    if env_kwargs:
        suite = dataclasses.replace(suite, env_kwargs={**suite.env_kwargs, **env_kwargs})
    suite = with_env_id(suite, V1_VEHICLE_ENV_IDS[vehicle])
    t0 = time.perf_counter()
    result = evaluate(VariantAgent(follower, parse_variant(variant)), suite, record="none")
    eps = result.episodes
    return {
        "vehicle": vehicle,
        "follower": follower,
        "variant": variant,
        "episodes": len(eps),
        "success": sum(e.success for e in eps),
        "collisions": sum(e.collision for e in eps),
        "person_collisions": sum(e.person_collision for e in eps),
        "stalls": sum(not e.success and not e.collision for e in eps),
        "mean_time": result.overall["mean_episode_time"],
        "wall_s": time.perf_counter() - t0,
    }


def table(rows: Sequence[dict[str, Any]]) -> str:
    head = "| vehicle | follower | variant | success | collisions (people) | stalls | time [s] |"
    lines = [head, "|---|---|---|---:|---:|---:|---:|"]
    for r in rows:
        n = r["episodes"]
        t = "-" if r["mean_time"] is None else f"{r['mean_time']:.1f}"
        lines.append(
            f"| {r['vehicle']} | {r['follower']} | {r['variant']} | {r['success']} / {n} | "
            f"{r['collisions']} ({r['person_collisions']}) | {r['stalls']} | {t} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicles", nargs="+", default=["tricycle_front", "ackermann"],
                    choices=sorted(V1_VEHICLE_ENV_IDS))  # fmt: skip
    ap.add_argument("--followers", nargs="+", default=["pid", "pure_pursuit", "stanley"])
    ap.add_argument("--variants", nargs="+", default=["plain", "margin=0.1"])  # 0.1: before
    ap.add_argument("--episodes", type=int, default=10, help="episodes per validation cell")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    ap.add_argument("--env-kwargs", type=json.loads, default=None,
                    help="gym.make keywords on top of the suite's, as JSON, e.g. "
                    "'{\"world\": {\"people\": {\"keep_clear\": 1.2}}}'")  # fmt: skip
    ap.add_argument("--quick", action="store_true",
                    help="the front tricycle only, 2 episodes per cell (a smoke run)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.quick:
        args.vehicles, args.episodes = ["tricycle_front"], 2
    try:  # before any episode runs
        for v in args.variants:
            parse_variant(v)
        check_output("--json", args.json)
    except (ValueError, UsageError) as exc:
        ap.error(str(exc))
    rows = []
    for vehicle in args.vehicles:
        spec = make_vehicle(vehicle).spec
        for follower in args.followers:
            if not applies_to(follower, spec):  # stop_turn_go on a steered vehicle
                print(f"({follower} cannot drive the {vehicle} vehicle: skipped)", flush=True)
                continue
            for variant in args.variants:
                rows.append(measure(vehicle, follower, variant, args.episodes, args.env_kwargs))
                print(table(rows[-1:]).splitlines()[-1], flush=True)
    print()
    print(table(rows))
    if args.json:
        Path(args.json).write_text(json.dumps({"args": vars(args), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()

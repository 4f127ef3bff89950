"""Ship the better of a PPO config's training seeds: the v1 chain's rule, stated before the runs.

Each shipped v1 model (``models/ppo_<vehicle>-v1/``) is the better of two trainings of its
committed config that differ only in ``--seed``: the run whose best checkpoint scores higher by
the config's ``select_by`` on the validation episodes (``best.json``'s metrics through
:func:`agents.selection.selection_score`; a tie keeps the lower seed). This module applies that
rule to run folders, copies the winner's files into the model folder and sets ``mobrob.seed``
in the config, so that ``mobrob train --config <config>`` makes the shipped model again::

    python -m agents.seed_pick --vehicle differential --runs-dir /tmp/runs_v1        # report
    python -m agents.seed_pick --vehicle differential --runs-dir /tmp/runs_v1 --ship # and ship

Run folders are named ``ppo_<vehicle>-v1_s<seed>`` (what ``scripts/remake_v1.sh`` writes).
The seed's comment in the config says which scores chose it: update it by hand.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from agents.selection import selection_score
from agents.suite import repo_root
from agents.train import RUN_FILES
from mobrob_gym.world.vehicles import VEHICLE_KINDS as VEHICLES

__all__ = ["SHIPPED_FILES", "RunScore", "pick", "run_score", "set_config_seed", "ship"]

#: what a shipped model folder holds: a run's files, less its checkpoints and TensorBoard logs
SHIPPED_FILES = RUN_FILES


@dataclass(frozen=True)
class RunScore:
    """One training run's best validation checkpoint: its seed, folder, rule and score."""

    seed: int
    run_dir: Path
    select_by: str
    score: tuple[float, ...]
    timesteps: int


def run_score(run_dir: Path, seed: int) -> RunScore:
    """The score of ``run_dir``'s best checkpoint (its ``best.json``; a missing one raises
    ``FileNotFoundError`` naming the run: it never evaluated, or it is still training)."""
    best = Path(run_dir) / "best.json"
    if not best.is_file():
        raise FileNotFoundError(
            f"{best} is missing: the run has no validated checkpoint yet (still training, or "
            "trained with mobrob.eval_freq 0)"
        )
    data = json.loads(best.read_text())
    rule = str(data.get("select_by", "success_xte"))
    return RunScore(int(seed), Path(run_dir), rule, selection_score(data, rule),
                    int(data.get("timesteps", -1)))  # fmt: skip


def pick(scores: Sequence[RunScore]) -> RunScore:
    """The run with the highest score; a tie goes to the lower seed. Runs selected by
    different rules cannot be compared: ``ValueError``."""
    if not scores:
        raise ValueError("no runs to pick from")
    rules = {s.select_by for s in scores}
    if len(rules) > 1:
        raise ValueError(f"the runs were selected by different rules {sorted(rules)}: retrain")
    return max(sorted(scores, key=lambda s: s.seed), key=lambda s: s.score)


def set_config_seed(config: Path, seed: int) -> bool:
    """Set the ``seed:`` line of the config's ``mobrob:`` section to ``seed`` (its comments
    kept); True if the file changed. A config without one raises ``ValueError``."""
    text = Path(config).read_text()
    match = re.search(r"^mobrob:\n(?:(?:  .*|\s*)\n)*?  seed: *(\d+)", text, re.MULTILINE)
    if match is None:
        raise ValueError(f"{config}: no 'seed:' line in its mobrob: section")
    new = text[: match.start(1)] + str(int(seed)) + text[match.end(1) :]
    if new != text:
        Path(config).write_text(new)
    return new != text


def ship(run: RunScore, model_dir: Path, config: Path) -> None:
    """Copy ``run``'s :data:`SHIPPED_FILES` into ``model_dir`` and set the config's seed."""
    model_dir = Path(model_dir)
    model_dir.mkdir(parents=True, exist_ok=True)
    missing = [f for f in SHIPPED_FILES if not (run.run_dir / f).is_file()]
    if missing:
        raise FileNotFoundError(f"{run.run_dir} lacks {', '.join(missing)}: the run did not finish")
    for name in SHIPPED_FILES:
        shutil.copy2(run.run_dir / name, model_dir / name)
    set_config_seed(config, run.seed)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", required=True, choices=VEHICLES)
    ap.add_argument("--runs-dir", required=True, type=Path, help="folder of ppo_<v>-v1_s<seed>")
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument(
        "--ship", action="store_true", help="copy the winner into models/ and set mobrob.seed"
    )
    args = ap.parse_args(argv)
    name = f"ppo_{args.vehicle}-v1"
    try:
        scores = [run_score(args.runs_dir / f"{name}_s{s}", s) for s in args.seeds]
        best = pick(scores)
    except (FileNotFoundError, ValueError) as exc:
        ap.error(str(exc))
    for s in scores:
        mark = "  <- ships" if s is best else ""
        print(f"{name} seed {s.seed}: {s.select_by} {list(s.score)} at {s.timesteps} steps{mark}")
    if args.ship:
        ship(best, repo_root() / "models" / name, repo_root() / "configs" / "ppo" / f"{name}.yaml")
        print(f"shipped seed {best.seed} to models/{name}; configs/ppo/{name}.yaml: seed "
              f"{best.seed} (update its comment)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

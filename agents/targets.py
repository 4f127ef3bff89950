"""Issue #15's targets, read off a leaderboard's per-cell results under one localiser.

The targets (held-out benchmark tracks, the v1 default, MCL): PPO's mean return is at least
the best *tuned* baseline's; its success rate is at least the best baseline's (tuned or
``:untuned``) minus 0.05; its collision rate is not above the baselines'. The last one reads
two ways, and both are reported: *strict*, not above the lowest baseline collision rate, and
*lenient*, not above the highest.

The leaderboard (``mobrob compare``, ``scripts/leaderboard_v1.sh``) pools the localisers in its
headline columns; the targets are on MCL alone, so :func:`agent_metrics` re-aggregates the
per-cell CSVs in ``<report>/results/`` (one row per track x vehicle x localiser, with its
episode count) over the cells of the chosen localiser, weighting each cell by its episodes.

    python -m agents.targets reports/v1_ackermann            # MCL, the default
    python -m agents.targets reports/v1_ackermann --localiser oracle
"""

from __future__ import annotations

import argparse
import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from agents.errors import UsageError

__all__ = ["AgentMetrics", "TargetVerdict", "agent_metrics", "check_targets", "main"]

#: success may trail the best baseline's by this much [-]
SUCCESS_MARGIN = 0.05


@dataclass(frozen=True)
class AgentMetrics:
    """One agent's episode-weighted means over the cells of one localiser."""

    agent: str
    episodes: int
    success_rate: float  # [-]
    mean_return: float  # [-]
    collision_rate: float  # [-]
    cross_track_rms: float  # [m], the cells' episode-weighted mean

    @property
    def is_ppo(self) -> bool:
        return self.agent.startswith("ppo:")

    @property
    def is_tuned_baseline(self) -> bool:
        return not self.is_ppo and not self.agent.endswith(":untuned")


@dataclass(frozen=True)
class TargetVerdict:
    """The three targets for one PPO agent against the baselines."""

    ppo: AgentMetrics
    best_tuned_return: float
    best_baseline_success: float
    min_baseline_collisions: float
    max_baseline_collisions: float

    @property
    def return_met(self) -> bool:
        return self.ppo.mean_return >= self.best_tuned_return

    @property
    def success_met(self) -> bool:
        return self.ppo.success_rate >= self.best_baseline_success - SUCCESS_MARGIN - 1e-12

    @property
    def collisions_met_strict(self) -> bool:
        return self.ppo.collision_rate <= self.min_baseline_collisions + 1e-12

    @property
    def collisions_met_lenient(self) -> bool:
        return self.ppo.collision_rate <= self.max_baseline_collisions + 1e-12

    def markdown_row(self) -> str:
        def mark(ok: bool) -> str:
            return "met" if ok else "**not met**"

        p = self
        return (
            f"| {p.ppo.agent} | {p.ppo.success_rate:.3f} vs {p.best_baseline_success:.3f} - "
            f"{SUCCESS_MARGIN:.2f}: {mark(p.success_met)} | {p.ppo.mean_return:.1f} vs "
            f"{p.best_tuned_return:.1f}: {mark(p.return_met)} | {p.ppo.collision_rate:.3f} vs "
            f"{p.min_baseline_collisions:.3f}-{p.max_baseline_collisions:.3f}: "
            f"strict {mark(p.collisions_met_strict)}, lenient {mark(p.collisions_met_lenient)} |"
        )


def _rows(results_dir: Path) -> list[Mapping[str, str]]:
    files = sorted(results_dir.glob("*.csv"))
    if not files:
        raise UsageError(
            f"{results_dir}: no per-agent result CSVs; run the leaderboard first "
            "(scripts/leaderboard_v1.sh VEHICLE --no-video)"
        )
    rows: list[Mapping[str, str]] = []
    for path in files:
        with path.open(newline="") as fh:
            rows += list(csv.DictReader(fh))
    return rows


def agent_metrics(report_dir: str | Path, localiser: str = "mcl") -> list[AgentMetrics]:
    """Each agent's metrics over the cells of ``localiser`` in ``report_dir/results``, the
    cells weighted by their episode counts; raises :class:`UsageError` when no cell ran
    under that localiser."""
    sums: dict[str, list[float]] = {}
    for row in _rows(Path(report_dir) / "results"):
        if row["cell"].rsplit("/", 1)[-1] != localiser:
            continue
        n = int(row["n_episodes"])
        acc = sums.setdefault(row["agent"], [0.0] * 5)
        acc[0] += n
        for i, key in enumerate(("success_rate", "mean_return", "collision_rate",
                                 "cross_track_rms"), start=1):  # fmt: skip
            acc[i] += n * float(row[key])
    if not sums:
        raise UsageError(f"{report_dir}: no cell ran under the localiser {localiser!r}")
    return [
        AgentMetrics(agent, int(a[0]), a[1] / a[0], a[2] / a[0], a[3] / a[0], a[4] / a[0])
        for agent, a in sorted(sums.items())
    ]


def check_targets(metrics: Sequence[AgentMetrics]) -> list[TargetVerdict]:
    """The verdict for every PPO agent in ``metrics`` against its baselines."""
    baselines = [m for m in metrics if not m.is_ppo]
    tuned = [m for m in baselines if m.is_tuned_baseline]
    if not tuned:
        raise UsageError("no tuned baseline among the agents: the targets compare with them")
    collisions = [m.collision_rate for m in baselines]
    return [
        TargetVerdict(
            ppo=m,
            best_tuned_return=max(t.mean_return for t in tuned),
            best_baseline_success=max(b.success_rate for b in baselines),
            min_baseline_collisions=min(collisions),
            max_baseline_collisions=max(collisions),
        )
        for m in metrics
        if m.is_ppo
    ]


def main(argv: Sequence[str] | None = None) -> None:
    p = argparse.ArgumentParser(
        prog="python -m agents.targets", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("reports", nargs="+", help="leaderboard folders (reports/v1_<vehicle>)")
    p.add_argument("--localiser", default="mcl", help="the cells to count (default: mcl)")
    a = p.parse_args(argv)
    print(f"Targets under {a.localiser} (success, return, collisions):\n")
    print("| PPO | success | return | collisions |\n|---|---|---|---|")
    for report in a.reports:
        for verdict in check_targets(agent_metrics(report, a.localiser)):
            print(verdict.markdown_row())


if __name__ == "__main__":
    main()

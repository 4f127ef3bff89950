"""Compare agents on one suite: leaderboard, plots, LEADERBOARD.md and GIFs in a report folder.

``reports/<name>/`` holds ``LEADERBOARD.md``, ``leaderboard.json``, ``results/<agent>.json``
(+ ``.csv`` and the trajectories ``.npz``), the plots of :mod:`agents.report`, and
``best_ppo.gif`` / ``best_baseline.gif`` (the best PPO agent and the best baseline on the
suite's first cell, same seed). Ranking: success rate (higher first), then cross-track RMS,
then mean episode time (lower first).

A suite with several localisers (``--localiser oracle mcl``) also gets, per localiser, the
success rate and the cross-track RMS over that localiser's cells
(:func:`by_localiser`): columns ``Success (oracle)``, ``XTE (oracle) [m]``, ... in
LEADERBOARD.md and keys ``success_rate@oracle``, ``cross_track_rms@oracle``, ... in
leaderboard.json, so a reader sees what localisation costs each agent.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from agents.evaluate import (
    METRIC_KEYS,
    EpisodeRunner,
    EvalResult,
    aggregate,
    evaluate,
    format_table,
)
from agents.fileio import atomic_write_json, atomic_write_text
from agents.policies import Agent, load_agent
from agents.report import (
    plot_cross_track,
    plot_learning_curve,
    plot_success_bars,
    plot_trajectories,
    safe_name,
)
from agents.suite import BenchmarkSuite

__all__ = [
    "LOCALISER_METRICS",
    "Comparison",
    "by_localiser",
    "compare",
    "leaderboard_markdown",
    "rank",
    "sort_key",
]

#: the metrics reported per localiser, with their column titles
LOCALISER_METRICS = {"success_rate": "Success", "cross_track_rms": "XTE"}


def _num(value: float, worst: float) -> float:
    return worst if value is None or math.isnan(value) else value


def sort_key(metrics: dict[str, float]) -> tuple[float, float, float]:
    """Leaderboard order: success rate desc, cross-track RMS asc, episode time asc."""
    return (
        -_num(metrics["success_rate"], 0.0),
        _num(metrics["cross_track_rms"], math.inf),
        _num(metrics["mean_episode_time"], math.inf),
    )


def rank(results: Sequence[EvalResult]) -> list[EvalResult]:
    """``results`` in leaderboard order (stable for ties)."""
    return sorted(results, key=lambda r: sort_key(r.overall))


def by_localiser(result: EvalResult) -> dict[str, float]:
    """``{"success_rate@<loc>": ..., "cross_track_rms@<loc>": ...}`` for each localiser of
    ``result``'s suite, over that localiser's episodes (NaN where it has none: skipped cells);
    empty for a suite with one localiser (the overall columns say it)."""
    locs = list(result.suite.localisers)
    if len(locs) < 2:
        return {}
    out: dict[str, float] = {}
    for loc in locs:
        metrics = aggregate([e for e in result.episodes if e.localiser == loc])
        for key in LOCALISER_METRICS:
            out[f"{key}@{loc}"] = metrics[key]
    return out


def leaderboard_markdown(
    results: Sequence[EvalResult],
    suite: BenchmarkSuite,
    figures: Sequence[Path] = (),
    out_dir: Path | None = None,
) -> str:
    """The LEADERBOARD.md text: the suite, the ranked table, the per-cell tables, figures."""
    ranked = rank(results)
    cells = suite.cells()
    lines = [
        f"# Leaderboard: {suite.name}",
        "",
        f"Env `{suite.env_id}`; {len(cells)} cells (tracks {', '.join(map(str, suite.tracks))}; "
        f"vehicles {', '.join(suite.vehicles)}; localisers {', '.join(suite.localisers)}"
        + (f"; scenarios {', '.join(suite.scenarios)}" if suite.scenarios else "")
        + f") x {suite.episodes} episodes, seeds {suite.base_seed}..."
        f"{suite.base_seed + suite.episodes - 1}; deterministic actions.",
        "Ranked by success rate, then cross-track RMS, then episode time."
        + (
            " Success and XTE (cross-track RMS) per localiser: over that localiser's cells."
            if len(suite.localisers) > 1
            else ""
        ),
        "",
    ]
    per_loc = [
        f"{title} ({loc})" + (" [m]" if key == "cross_track_rms" else "")
        for loc in (suite.localisers if len(suite.localisers) > 1 else ())
        for key, title in LOCALISER_METRICS.items()
    ]
    lines += [
        "| Rank | Agent | Success | Cross-track RMS [m] | Episode time [s] | Collisions | "
        "Return | Localisation RMSE [m] |" + "".join(f" {c} |" for c in per_loc),
        "|---:|---|---:|---:|---:|---:|---:|---:|" + "---:|" * len(per_loc),
    ]
    for i, r in enumerate(ranked, 1):
        m = r.overall
        cols = [_md(m[k]) for k in METRIC_KEYS] + [_md(v) for v in by_localiser(r).values()]
        lines.append(f"| {i} | {r.agent} | " + " | ".join(cols) + " |")
    lines += ["", "## Per cell", ""]
    for r in ranked:
        lines += [f"### {r.agent}", "", "```", format_table(list(r.cells.items())), "```", ""]
    if figures:
        lines += ["## Figures", ""]
        for fig in figures:
            rel = fig.relative_to(out_dir) if out_dir is not None else fig
            lines += [f"![{fig.stem}]({rel.as_posix()})", ""]
    return "\n".join(lines)


def _md(value: float) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.3f}"


@dataclass
class Comparison:
    """What :func:`compare` produced."""

    out_dir: Path
    results: list[EvalResult]  # leaderboard order
    figures: list[Path] = field(default_factory=list)
    videos: list[Path] = field(default_factory=list)


def compare(
    agents: Sequence[str | Agent],
    suite: BenchmarkSuite,
    out_dir: str | Path,
    *,
    video: bool = True,
    learning_curves: Sequence[Path] = (),
    on_result: Callable[[EvalResult], None] | None = None,
    runner: EpisodeRunner | None = None,
) -> Comparison:
    """Evaluate every agent on ``suite`` (same seeds) and write the report folder
    (``runner``: how the episodes run, as in :func:`agents.evaluate.evaluate`)."""
    out_dir = Path(out_dir)
    loaded = [a if isinstance(a, Agent) else load_agent(a) for a in agents]
    names = [a.name for a in loaded]
    if len(set(names)) != len(names):
        raise ValueError(f"agents must be distinct, got {names}")
    results = []
    for agent in loaded:
        result = evaluate(agent, suite, record="first", runner=runner)
        stem = out_dir / "results" / safe_name(agent.name)
        result.write_json(stem.with_suffix(".json"))
        result.write_csv(stem.with_suffix(".csv"))
        result.save_trajectories(stem.with_suffix(".npz"))
        results.append(result)
        if on_result is not None:
            on_result(result)
    ranked = rank(results)
    by_name = {a.name: a for a in loaded}
    figures: list[Path] = [plot_success_bars(ranked, out_dir)]
    figures += plot_trajectories(ranked, out_dir)
    figures += plot_cross_track(ranked, out_dir)
    runs = list(learning_curves) + [
        a.run_dir for a in loaded if a.kind == "ppo" and a.run_dir is not None
    ]
    for run in dict.fromkeys(runs):
        fig = plot_learning_curve(Path(run), out_dir)
        if fig is not None:
            figures.append(fig)
    videos = []
    if video:
        from agents.video import record_gif

        cell = suite.cells()[0]
        kwargs = {**dict(suite.env_kwargs), **cell.env_kwargs()}
        for kind, out_name in (("ppo", "best_ppo.gif"), ("baseline", "best_baseline.gif")):
            best = next((r for r in ranked if by_name[r.agent].kind == kind), None)
            if best is not None:
                videos.append(
                    record_gif(
                        by_name[best.agent],
                        out_dir / out_name,
                        env_id=suite.env_id,
                        env_kwargs=kwargs,
                        seed=suite.base_seed,
                        max_steps=suite.max_episode_steps,
                    ).path
                )
    atomic_write_json(
        out_dir / "leaderboard.json",
        [
            {
                "rank": i,
                "agent": r.agent,
                "kind": by_name[r.agent].kind,
                **r.overall,
                **by_localiser(r),
            }
            for i, r in enumerate(ranked, 1)
        ],
    )
    md = leaderboard_markdown(ranked, suite, figures + videos, out_dir)
    atomic_write_text(out_dir / "LEADERBOARD.md", md + "\n")
    return Comparison(out_dir=out_dir, results=ranked, figures=figures, videos=videos)

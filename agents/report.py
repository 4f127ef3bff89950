"""Report plots (matplotlib, Agg backend): trajectories, cross-track error, learning curve,
success-rate bars. Each function writes one PNG atomically and returns its path.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import EngFormatter

from agents.evaluate import EvalResult
from agents.fileio import atomic_write_bytes

__all__ = [
    "plot_cross_track",
    "plot_learning_curve",
    "plot_success_bars",
    "plot_trajectories",
    "read_csv_columns",
    "safe_name",
]

_COLOURS = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def _colour(k: int, n: int) -> Any:
    """Agent ``k`` of ``n``'s line colour: the default cycle, or tab20 when it has too few
    colours for every agent to get its own."""
    if n <= len(_COLOURS):
        return _COLOURS[k % len(_COLOURS)]
    return plt.get_cmap("tab20")(k % 20)


def _legend_outside(ax: plt.Axes) -> None:
    """The legend right of the axes, where it hides no line (``_save`` crops to it)."""
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)


def safe_name(text: str) -> str:
    """A file-name-safe version of an agent or cell label."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text).strip("_")


def _save(fig: plt.Figure, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def _cells(results: Sequence[EvalResult]) -> list[str]:
    seen: dict[str, None] = {}
    for r in results:
        for tr in r.trajectories:
            seen.setdefault(tr.cell, None)
    return list(seen)


def plot_trajectories(results: Sequence[EvalResult], out_dir: Path) -> list[Path]:
    """Per cell: every agent's first episode, true path solid and estimate dashed, over the
    reference path (grey) and the walls (black)."""
    paths = []
    for cell in _cells(results):
        fig, ax = plt.subplots(figsize=(7, 7))
        drawn_scene = False
        for k, r in enumerate(results):
            tr = next((t for t in r.trajectories if t.cell == cell), None)
            if tr is None:
                continue
            if not drawn_scene:
                if tr.walls is not None and len(tr.walls):
                    w = tr.walls
                    ax.plot(w[:, [0, 2]].T, w[:, [1, 3]].T, color="black", lw=1.0)
                if tr.reference is not None:
                    ax.plot(
                        tr.reference[:, 0],
                        tr.reference[:, 1],
                        color="0.6",
                        lw=6,
                        alpha=0.5,
                        solid_capstyle="round",
                        label="reference path",
                    )
                drawn_scene = True
            c = _colour(k, len(results))
            ax.plot(
                tr.true_pose[:, 0], tr.true_pose[:, 1], color=c, lw=1.6, label=f"{r.agent} (true)"
            )
            ax.plot(
                tr.estimated_pose[:, 0],
                tr.estimated_pose[:, 1],
                color=c,
                lw=1.0,
                ls="--",
                label=f"{r.agent} (estimate)",
            )
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"Trajectories: {cell} (seed {results[0].suite.base_seed})")
        _legend_outside(ax)
        paths.append(_save(fig, out_dir / f"trajectories_{safe_name(cell)}.png"))
    return paths


def plot_cross_track(results: Sequence[EvalResult], out_dir: Path) -> list[Path]:
    """Per cell: cross-track error over time of every agent's first episode."""
    paths = []
    for cell in _cells(results):
        fig, ax = plt.subplots(figsize=(8, 3.5))
        for k, r in enumerate(results):
            tr = next((t for t in r.trajectories if t.cell == cell), None)
            if tr is not None:
                ax.plot(
                    tr.time,
                    tr.cross_track_error,
                    color=_colour(k, len(results)),
                    lw=1.2,
                    label=r.agent,
                )
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("cross-track error [m]")
        ax.set_title(f"Cross-track error: {cell}")
        _legend_outside(ax)
        paths.append(_save(fig, out_dir / f"cross_track_{safe_name(cell)}.png"))
    return paths


def plot_success_bars(results: Sequence[EvalResult], out_dir: Path) -> Path:
    """Overall success rate per agent, with each cell's as a thin tick."""
    fig, ax = plt.subplots(figsize=(max(5, 1.2 * len(results)), 3.8))
    x = np.arange(len(results))
    ax.bar(
        x,
        [r.overall["success_rate"] for r in results],
        color=[_colour(k, len(results)) for k in range(len(results))],
    )
    for k, r in enumerate(results):
        cell_rates = [m["success_rate"] for m in r.cells.values()]
        ax.scatter(np.full(len(cell_rates), k), cell_rates, color="black", marker="_", s=200)
    ax.set_xticks(x, [r.agent for r in results], rotation=30, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate [-]")
    ax.set_title("Success rate (bar: overall, ticks: per cell)")
    return _save(fig, out_dir / "success_rate.png")


def read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    """A numeric CSV's columns as float arrays (empty cells become NaN)."""
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2:
        return {}
    head, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(head):
        vals = []
        for r in body:
            try:
                vals.append(float(r[j]) if j < len(r) and r[j] != "" else math.nan)
            except ValueError:
                vals.append(math.nan)
        out[name] = np.asarray(vals)
    return out


def _rolling(y: np.ndarray, window: int) -> np.ndarray:
    ok = np.isfinite(y)
    if not ok.any():
        return y
    w = max(1, min(window, int(ok.sum())))
    vals = np.where(ok, y, 0.0)
    num = np.convolve(vals, np.ones(w), mode="full")[: len(y)]
    den = np.convolve(ok.astype(float), np.ones(w), mode="full")[: len(y)]
    return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def plot_learning_curve(run_dir: Path, out_dir: Path, window: int = 50) -> Path | None:
    """Training return and success rate (rolling means over ``window`` episodes) against env
    steps, from ``episodes.csv``; the training-time evaluations (the config's ``eval_suite``)
    from ``evaluations.csv`` as markers."""
    ep_file = run_dir / "episodes.csv"
    if not ep_file.is_file():
        return None
    ep = read_csv_columns(ep_file)
    if not ep:
        return None
    order = np.argsort(ep["timesteps"], kind="stable")
    t = ep["timesteps"][order]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    ax1.plot(t, ep["return"][order], color="0.8", lw=0.6, label="episode")
    ax1.plot(
        t, _rolling(ep["return"][order], window), color="C0", lw=1.6, label=f"mean of {window}"
    )
    ax1.set_xlabel("env steps")
    ax1.set_ylabel("training return [-]")
    ax1.legend(fontsize=7)
    succ = ep.get("success")
    if succ is not None and np.isfinite(succ).any():
        ax2.plot(
            t,
            _rolling(succ[order], window),
            color="C1",
            lw=1.6,
            label=f"training (mean of {window})",
        )
    ev_file = run_dir / "evaluations.csv"
    if ev_file.is_file():
        ev = read_csv_columns(ev_file)
        if ev:
            ax2.plot(
                ev["timesteps"], ev["success_rate"], "o-", color="C2", ms=4, label="eval_suite"
            )
    ax2.set_ylim(-0.02, 1.02)
    for ax in (ax1, ax2):  # 400 k, not 400000 (long labels ran into each other)
        ax.xaxis.set_major_formatter(EngFormatter(sep=" "))
    ax2.set_xlabel("env steps")
    ax2.set_ylabel("success rate [-]")
    ax2.legend(fontsize=7)
    fig.suptitle(f"Learning curve: {run_dir.name}")
    return _save(fig, out_dir / f"learning_curve_{safe_name(run_dir.name)}.png")

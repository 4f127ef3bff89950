"""Collect the v1 baseline sweeps into configs/baselines/<vehicle>.yaml and a results table.

After ``scripts/tune_baselines_v1.sh``: for every ``sweeps/baselines_v1_<controller>/`` and
vehicle, the best trial among those that ran the whole validation suite (by
its last Tune report: every cell; ASHA stops a poor trial after the first track) by the
sweep's score, its controller section written into ``configs/baselines/<vehicle>.yaml`` (the
other sections kept), and a Markdown table of every controller's trials and best values on
stdout (for docs/baselines_results.md)::

    python scripts/collect_tuned_baselines.py [--sweeps sweeps] [--commit HASH]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.sweep import load_sweep, score_of  # noqa: E402
from baselines.registry import CONFIG_DIR, CONTROLLER_NAMES  # noqa: E402

VEHICLES = ("differential", "tricycle_front", "tricycle_rear", "ackermann")


def _last_reports(sweep_dir: Path, vehicle: str) -> dict[str, dict]:
    """trial id -> its last Tune report (the metrics over every cell it ran)."""
    out = {}
    for result in (sweep_dir / f"tune_{vehicle}").glob("*/result.json"):
        lines = [ln for ln in result.read_text().splitlines() if ln.strip()]
        if lines:
            last = json.loads(lines[-1])
            out[str(last["trial_id"])] = last
    return out


def best_trials(sweep_dir: Path, score: dict[str, float]) -> dict[str, dict]:
    """vehicle -> the best complete trial: ``score``, ``trial``, ``metrics`` (its last report,
    over the whole suite), ``config`` (the baselines mapping it ran), ``trials``, ``complete``.
    A trial is complete when its last report covers as many episodes as any trial's."""
    rows = list(csv.DictReader((sweep_dir / "trials.csv").open()))
    out: dict[str, dict] = {}
    for vehicle in sorted({r["vehicle"] for r in rows}):
        mine = [r for r in rows if r["vehicle"] == vehicle and r["status"] == "ok"]
        last = _last_reports(sweep_dir, vehicle)
        reports = [last[r["trial_id"]] for r in mine if r["trial_id"] in last]
        if not reports:
            continue
        most = max(int(m["episodes"]) for m in reports)
        done = []
        for m in reports:
            if int(m["episodes"]) == most:
                run = sweep_dir / "trials" / m["trial_id"]
                params = yaml.safe_load((run / "params.yaml").read_text())
                done.append((score_of(m, score), m["trial_id"], m, params))
        s, trial, metrics, params = max(done, key=lambda t: t[0])
        out[vehicle] = {"score": s, "trial": trial, "metrics": metrics, "config": params,
                        "trials": len([r for r in rows if r["vehicle"] == vehicle]),
                        "complete": len(done), "episodes": most}  # fmt: skip
    return out


def _value(v):
    return v


def write_config(vehicle: str, sections: dict[str, dict], note: str) -> Path:
    """configs/baselines/<vehicle>.yaml with the tuned sections (the others from untuned/)."""
    untuned = yaml.safe_load((CONFIG_DIR / "untuned" / f"{vehicle}.yaml").read_text())
    lines = [
        f"# Defaults of the classical followers for the {vehicle} vehicle, tuned on the v1",
        "# world's validation tracks (configs/sweep/baselines_v1_<controller>.yaml, 8 trials per",
        f"# controller; {note}; docs/baselines_results.md). The hand-set ones:",
        "# configs/baselines/untuned/ (names pid:untuned, ...). Each section overrides the",
        "# controller's Params dataclass; units as documented there.",
    ]
    for name in untuned:
        section = {k: v for k, v in (sections.get(name) or untuned[name]).items() if k != "safety"}
        lines.append(f"{name}:")
        for key, value in section.items():
            lines.append(f"  {key}: {_value(value)}")
        if "safety" in untuned[name]:
            lines.append("  safety:")
            for key, value in untuned[name]["safety"].items():
                lines.append(f"    {key}: {_value(value)}")
    path = CONFIG_DIR / f"{vehicle}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sweeps", default=str(ROOT / "sweeps"), help="the sweeps' folder")
    p.add_argument("--commit", default="?", help="the commit the sweeps ran on (for the note)")
    a = p.parse_args()
    found: dict[str, dict[str, dict]] = {}
    for name in CONTROLLER_NAMES:
        d = Path(a.sweeps) / f"baselines_v1_{name}"
        if (d / "trials.csv").is_file():
            sweep = load_sweep(ROOT / "configs" / "sweep" / f"baselines_v1_{name}.yaml")
            found[name] = best_trials(d, dict(sweep.score))
    print("| vehicle | baseline | trials (complete) | score | success | XTE RMS [m] | "
          "collisions | return | best values |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for vehicle in VEHICLES:
        sections = {}
        for name, per_vehicle in found.items():
            b = per_vehicle.get(vehicle)
            if b is None:
                continue
            section = dict(b["config"][name])
            sections[name] = section
            sweep = load_sweep(ROOT / "configs" / "sweep" / f"baselines_v1_{name}.yaml")
            tuned = ", ".join(f"{k} {section[k]:.3g}" for k in sweep.space)
            m = b["metrics"]
            xte = m["cross_track_rms"]
            print(f"| {vehicle} | {name} | {b['trials']} ({b['complete']}) | {b['score']:.3f} | "
                  f"{m['success_rate']:.3f} | {xte if math.isnan(xte) else round(xte, 3)} | "
                  f"{m['collision_rate']:.3f} | {m['mean_return']:.1f} | {tuned} |")  # fmt: skip
        if sections:
            write_config(vehicle, sections, f"commit {a.commit}")


if __name__ == "__main__":
    main()

"""``mobrob sweep``: Ray Tune trials of PPO training or of a baseline's parameters.

Output folder (default ``sweeps/<name>/``)::

    trials/<trial id>/      each trial's run: a PPO run folder (config.yaml, model.zip,
                            best_model.zip, evaluations.csv, ...) or, for a baseline,
                            params.yaml (its controller section) and metrics.json
    tune/, tune_<vehicle>/  Ray Tune's experiment (state for resuming, per-trial results)
    trials.csv              one row per trial: status, score, metrics, parameters, error
    best.yaml               ppo: the best trial's config, a zoo file for mobrob train --config
    best_<vehicle>.yaml     baseline: configs/baselines/<vehicle>.yaml with the best section

A PPO trial reports after every evaluation on the suite (``eval_freq``); a baseline trial after
every cell of the suite (the metrics so far). ASHA compares trials at equal report counts.
A baseline's best is picked among the trials that ran every cell of the suite (a trial that ASHA
stopped early scored on fewer episodes); a PPO trial's score is its best evaluation.
A trial that raises is recorded with its error; the others go on. An interrupted sweep
(Ctrl-C) keeps Tune's state in ``tune*/``; ``--resume`` continues it with
``Tuner.restore`` (unfinished trials are started again; ``--retry-errored`` also reruns the
failed ones).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from agents.errors import UsageError
from agents.evaluate import METRIC_KEYS
from agents.fileio import atomic_write_json, atomic_write_text
from agents.policies import BaselineAgent
from agents.sweep import SweepConfig, param_space, score_of, set_dotted, start_points
from mobrob_gym.config import to_dict

__all__ = ["SweepResult", "TunedBaseline", "run_sweep"]

METRIC = "score"


class TunedBaseline(BaselineAgent):
    """A baseline built with an explicit per-controller config (a sweep trial's parameters)."""

    def __init__(self, name: str, config: Mapping[str, Any]) -> None:
        super().__init__(name)
        self.config = dict(config)

    def policy_for(self, env: Any) -> Any:
        from baselines import make_controller

        return make_controller(self.name, env, config=self.config)


# ---------------------------------------------------------------- trials (run in Ray workers


def _enter_checkout(cwd: str) -> None:
    """Tune starts a trial in its own folder; relative config paths mean the driver's cwd."""
    if os.path.isdir(cwd):
        os.chdir(cwd)
    import mobrob_gym  # noqa: F401  (registers the env ids in the worker)


def _trial_dir(out: str) -> Path:
    from ray import tune

    path = Path(out) / "trials" / tune.get_context().get_trial_id()
    path.mkdir(parents=True, exist_ok=True)
    return path


def ppo_trial_config(sweep: SweepConfig, params: Mapping[str, Any]) -> Any:
    """The trial's :class:`~agents.ppo_config.PPOConfig`: base block, overrides, parameters,
    scored on the sweep's suite."""
    from agents.ppo_config import (
        MOBROB_SECTION,
        OWN_KEYS,
        load_ppo_config,
        ppo_config_from_mapping,
        ppo_config_to_yaml,
    )

    base = load_ppo_config(_from_checkout(sweep.base), sweep.env_id)
    resolved = yaml.safe_load(ppo_config_to_yaml(base))
    block = dict(resolved[base.env_id])  # the zoo's keys
    own = dict(resolved.get(MOBROB_SECTION) or {})  # mobrob train's (eval_suite, eval_freq, ...)
    own["eval_suite"] = sweep.suite
    for key, value in {**dict(sweep.overrides), **dict(params)}.items():
        set_dotted(own if key.split(".")[0] in OWN_KEYS else block, key, value)
    config = ppo_config_from_mapping(base.env_id, block, own)
    if config.eval_freq <= 0:
        raise UsageError("a ppo sweep needs eval_freq > 0 (the trials report after each one)")
    return config


def _from_checkout(path: str | None) -> str:
    from agents.suite import repo_root

    p = Path(str(path))
    if not p.exists() and not p.is_absolute() and (repo_root() / p).exists():
        return str(repo_root() / p)
    return str(p)


def _ppo_trial(params: dict[str, Any], sweep: SweepConfig, out: str, cwd: str) -> None:
    from ray import tune
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.train import train

    _enter_checkout(cwd)
    config = ppo_trial_config(sweep, params)
    run_dir = _trial_dir(out)
    evaluations = run_dir / "evaluations.csv"
    reported = [0]

    def report_new() -> None:
        if not evaluations.is_file():
            return
        with evaluations.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
        for row in rows[reported[0] :]:
            metrics = {k: float(v) for k, v in row.items() if k != "time"}
            tune.report({METRIC: score_of(metrics, sweep.score), **metrics})
        reported[0] = len(rows)

    class ReportEvaluations(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self._size = -1

        def _on_step(self) -> bool:
            size = evaluations.stat().st_size if evaluations.is_file() else -1
            if size != self._size:
                self._size = size
                report_new()
            return True

    train(config, run_dir, overwrite=True, callbacks=[ReportEvaluations()])
    report_new()  # the final evaluation runs after the last step
    if reported[0] == 0:
        raise RuntimeError(f"trial {run_dir.name} made no evaluation (eval_freq too large?)")


def _baseline_trial(
    params: dict[str, Any], sweep: SweepConfig, vehicle: str, out: str, cwd: str
) -> None:
    from ray import tune

    from agents.evaluate import aggregate, evaluate
    from agents.suite import load_suite

    _enter_checkout(cwd)
    data = baseline_config(sweep, vehicle, params)
    agent = TunedBaseline(str(sweep.controller), data)
    run_dir = _trial_dir(out)
    atomic_write_text(run_dir / "params.yaml", yaml.safe_dump(to_dict(data), sort_keys=False))
    suite = load_suite(sweep.suite).replace(env_id=sweep.env_id, vehicles=(vehicle,))
    done: list[Any] = []

    def on_cell(cell: Any, records: list[Any]) -> None:
        done.extend(records)
        metrics = aggregate(done)
        tune.report({METRIC: score_of(metrics, sweep.score), "episodes": len(done), **metrics})

    result = evaluate(agent, suite, record="none", on_cell=on_cell)
    atomic_write_json(run_dir / "metrics.json", result.overall)


def baseline_config(sweep: SweepConfig, vehicle: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """``configs/baselines/<vehicle>.yaml`` with the controller's section updated by
    ``params`` (dotted keys), the mapping :func:`baselines.make_controller` takes as config."""
    from baselines.registry import CONFIG_DIR
    from mobrob_gym.config import load_yaml

    path = CONFIG_DIR / f"{vehicle}.yaml"
    data = {k: dict(v or {}) for k, v in (load_yaml(path) if path.is_file() else {}).items()}
    section = dict(data.get(str(sweep.controller)) or {})
    for key, value in {**dict(sweep.overrides), **dict(params)}.items():
        set_dotted(section, key, value)
    data[str(sweep.controller)] = section
    return data


# ---------------------------------------------------------------- the driver


@dataclass
class SweepResult:
    """What :func:`run_sweep` produced."""

    out_dir: Path
    rows: list[dict[str, Any]]  # the trials.csv rows
    best: dict[str, Path] = field(default_factory=dict)  # experiment -> best YAML
    failed: list[dict[str, Any]] = field(default_factory=list)  # rows with an error
    incomplete: list[str] = field(default_factory=list)  # experiments short of their trials


def _experiments(sweep: SweepConfig) -> list[tuple[str, str | None]]:
    """(Tune experiment folder name, vehicle) pairs."""
    if sweep.kind == "ppo":
        return [("tune", None)]
    return [(f"tune_{v}", v) for v in sweep.vehicles]


def _trainable(sweep: SweepConfig, vehicle: str | None, out: Path) -> Any:
    from ray import tune

    cwd = os.getcwd()
    if sweep.kind == "ppo":
        fn = tune.with_parameters(_ppo_trial, sweep=sweep, out=str(out), cwd=cwd)
    else:
        fn = tune.with_parameters(
            _baseline_trial, sweep=sweep, vehicle=vehicle, out=str(out), cwd=cwd
        )
    return tune.with_resources(fn, {"cpu": sweep.cpus_per_trial})


def _tuner(sweep: SweepConfig, vehicle: str | None, out: Path, name: str) -> Any:
    from ray import tune

    search_alg = None
    if sweep.algorithm == "optuna":
        import optuna
        from ray.tune.search.optuna import OptunaSearch

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        search_alg = OptunaSearch(
            points_to_evaluate=start_points(sweep, vehicle) if vehicle else None,
            sampler=optuna.samplers.TPESampler(seed=sweep.seed),
        )
    scheduler = None
    if sweep.scheduler == "asha":
        from ray.tune.schedulers import ASHAScheduler

        scheduler = ASHAScheduler(
            grace_period=sweep.grace_period,
            reduction_factor=sweep.reduction_factor,
            max_t=sweep.max_t,
        )
    return tune.Tuner(
        _trainable(sweep, vehicle, out),
        param_space=param_space(sweep),
        tune_config=tune.TuneConfig(
            metric=METRIC,
            mode="max",
            search_alg=search_alg,
            scheduler=scheduler,
            num_samples=sweep.num_samples,
            max_concurrent_trials=sweep.max_concurrent,
            reuse_actors=True,
        ),
        run_config=tune.RunConfig(
            name=name,
            storage_path=str(out),
            failure_config=tune.FailureConfig(max_failures=0, fail_fast=False),
            verbose=0,
        ),
    )


def _expected_trials(sweep: SweepConfig) -> int:
    n = sweep.num_samples
    for spec in sweep.space.values():
        if isinstance(spec, Mapping) and "grid" in spec:
            n *= len(spec["grid"])
    return n


def _rows(results: Any, sweep: SweepConfig, name: str, vehicle: str | None, out: Path):
    rows = []
    for result in results:
        metrics = dict(result.metrics or {})
        trial_id = metrics.get("trial_id") or Path(result.path).name
        df = result.metrics_dataframe
        best: dict[str, Any] = {}
        if df is not None and METRIC in df and len(df):
            # ppo: the best evaluation (the best checkpoint); baseline: the last report, the
            # metrics over every cell it ran (an earlier one covers fewer episodes)
            at = df[METRIC].idxmax() if sweep.kind == "ppo" else df.index[-1]
            best = df.loc[at].to_dict()
        error = None
        if result.error is not None:
            text = str(result.error).strip().splitlines()
            error = next((ln for ln in reversed(text) if ln.strip()), type(result.error).__name__)
        if error:
            status = "error"
        elif metrics.get("done") or best:
            status = "ok"  # finished, or stopped by ASHA after reporting
        else:
            status = "unfinished"  # interrupted before its first report
        row: dict[str, Any] = {
            "experiment": name,
            "vehicle": vehicle or "",
            "trial_id": trial_id,
            "status": status,
            METRIC: best.get(METRIC, math.nan),
            "reports": int(df.shape[0]) if df is not None else 0,
        }
        for key in ("timesteps", "episodes", *METRIC_KEYS):
            if key in best:
                row[key] = best[key]
        row["run_dir"] = str(out / "trials" / str(trial_id))
        for key in sweep.space:
            row[f"param/{key}"] = (result.config or {}).get(key)
        row["error"] = error or ""
        rows.append(row)
    return rows


def _write_best(sweep: SweepConfig, rows: list[dict[str, Any]], vehicle: str | None, out: Path):
    ok = [r for r in rows if r["status"] == "ok" and not math.isnan(float(r[METRIC]))]
    if not ok:
        return None
    if sweep.kind == "baseline":  # compare like with like: the trials that ran every cell
        most = max(int(r["reports"]) for r in ok)
        ok = [r for r in ok if int(r["reports"]) == most]
    best = max(ok, key=lambda r: r[METRIC])
    params = {k[len("param/") :]: v for k, v in best.items() if k.startswith("param/")}
    header = (
        f"# Best trial {best['trial_id']} of sweep {sweep.name} ({sweep.source}): "
        f"score {best[METRIC]:.4f} on {sweep.suite}\n"
    )
    if sweep.kind == "ppo":
        from agents.ppo_config import ppo_config_to_yaml

        text = ppo_config_to_yaml(ppo_trial_config(sweep, params))
        path = out / "best.yaml"
    else:
        data = baseline_config(sweep, str(vehicle), params)
        text = yaml.safe_dump(to_dict(data), sort_keys=False)
        path = out / f"best_{vehicle}.yaml"
    atomic_write_text(path, header + text)
    return path


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    columns: list[str] = []
    for row in rows:
        columns += [k for k in row if k not in columns]
    columns = [c for c in columns if c != "error"] + ["error"]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, restval="")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def run_sweep(
    sweep: SweepConfig,
    out_dir: str | Path | None = None,
    *,
    resume: bool = False,
    retry_errored: bool = False,
    overwrite: bool = False,
) -> SweepResult:
    """Run (or resume) ``sweep`` on the connected Ray; write the folder of the module docstring.

    Needs a running Ray (:func:`agents.ray_runtime.ray_session`).
    """
    from ray import tune

    out = Path(out_dir or Path("sweeps") / sweep.name).resolve()
    experiments = _experiments(sweep)
    exists = any((out / name).exists() for name, _ in experiments)
    if exists and not resume:
        if not overwrite:
            raise UsageError(
                f"{out} already holds this sweep; continue it with --resume or start over "
                "with --overwrite"
            )
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "sweep.yaml", yaml.safe_dump(to_dict(_as_data(sweep)), sort_keys=False))
    all_rows: list[dict[str, Any]] = []
    result = SweepResult(out_dir=out, rows=all_rows)
    for name, vehicle in experiments:
        path = out / name
        if resume and tune.Tuner.can_restore(str(path)):
            tuner = tune.Tuner.restore(
                str(path),
                _trainable(sweep, vehicle, out),
                resume_unfinished=True,
                resume_errored=False,
                restart_errored=retry_errored,
                param_space=param_space(sweep),
            )
        else:
            tuner = _tuner(sweep, vehicle, out, name)
        grid = tuner.fit()
        rows = _rows(grid, sweep, name, vehicle, out)
        all_rows += rows
        _write_csv(out / "trials.csv", all_rows)
        best = _write_best(sweep, rows, vehicle, out)
        if best is not None:
            result.best[name] = best
        if sum(r["status"] != "unfinished" for r in rows) < _expected_trials(sweep):
            result.incomplete.append(name)
    result.failed = [r for r in all_rows if r["status"] == "error"]
    return result


def _as_data(sweep: SweepConfig) -> dict[str, Any]:
    from dataclasses import asdict

    return json.loads(json.dumps(asdict(sweep), default=str))

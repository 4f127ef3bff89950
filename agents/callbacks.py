"""Training callbacks: atomic checkpoints, held-out evaluation with the best model, an
episode log (the learning curve), and a CSV logger format that appends when a run resumes.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import CSVOutputFormat

from agents.checkpoints import (  # re-exported: they lived here before
    CHECKPOINT_RE,
    latest_checkpoint,
    save_checkpoint,
)
from agents.fileio import (
    atomic_save_model,
    atomic_save_pickle,
    atomic_write_json,
    atomic_write_text,
)
from agents.selection import (  # re-exported
    DEFAULT_SELECT_BY,
    SELECT_RULES,
    check_select_by,
    selection_score,
)
from agents.suite import BenchmarkSuite

__all__ = [
    "CHECKPOINT_RE",
    "SELECT_RULES",
    "EpisodeLogCallback",
    "HeldOutEvalCallback",
    "PeriodicCheckpointCallback",
    "ResumableCSVOutputFormat",
    "check_select_by",
    "latest_checkpoint",
    "save_checkpoint",
    "selection_score",
    "truncate_after",
]


class PeriodicCheckpointCallback(BaseCallback):
    """Checkpoint every ``freq`` env steps (counted from ``model.num_timesteps``)."""

    def __init__(self, folder: Path, freq: int, keep: int = 5) -> None:
        super().__init__()
        self.folder = folder
        self.freq = freq
        self.keep = keep
        self._next = 0

    def _on_training_start(self) -> None:
        self._next = (int(self.model.num_timesteps) // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            save_checkpoint(self.model, self.folder, self.keep)
            self._next = (self.num_timesteps // self.freq + 1) * self.freq
        return True


class HeldOutEvalCallback(BaseCallback):
    """Evaluate on a benchmark suite's held-out cells every ``freq`` env steps; keep the best.

    The score is ``select_by``'s (:data:`SELECT_RULES`): by default the leaderboard's order,
    success rate, then lower cross-track RMS; ``success_return``: success rate, then higher
    mean return. A checkpoint replaces the best only if its score is strictly higher. Every
    evaluation uses the suite's fixed seeds, so scores compare across evaluations. The best
    model goes to ``best_model.zip`` with its statistics in ``best_model_vecnormalize.pkl``
    and its metrics, the rule and its score in ``best.json``; each evaluation is appended to
    ``evaluations.csv`` and logged under ``eval/``. On resume the best score is recomputed
    from ``best.json``'s metrics; a ``best.json`` without the rule (written before the rule
    existed) was picked by ``success_xte``, and one picked by another rule than
    ``select_by`` raises a ValueError (its best would not be the rule's).
    """

    def __init__(
        self, suite: BenchmarkSuite, run_dir: Path, freq: int, select_by: str = DEFAULT_SELECT_BY
    ) -> None:
        super().__init__()
        self.suite = suite
        self.run_dir = run_dir
        self.freq = freq
        self.select_by = check_select_by(select_by)
        self._next = 0
        self.last_eval_step = -1
        self.seconds = 0.0  # wall time in evaluate_now, all calls [s]
        self.best: tuple[float, ...] | None = None
        best_file = run_dir / "best.json"
        if best_file.is_file():
            data = json.loads(best_file.read_text())
            stored = data.get("select_by", DEFAULT_SELECT_BY)
            if stored != self.select_by:
                raise ValueError(
                    f"{best_file} was picked by select_by {stored!r}, but this run selects by "
                    f"{self.select_by!r}: resume with the run's own mobrob.select_by"
                )
            self.best = selection_score(data, self.select_by)

    def _on_training_start(self) -> None:
        self._next = (int(self.model.num_timesteps) // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self.evaluate_now()
            self._next = (self.num_timesteps // self.freq + 1) * self.freq
        return True

    def evaluate_now(self) -> dict[str, float]:
        from agents.evaluate import evaluate
        from agents.policies import PPOAgent

        start = time.perf_counter()
        self.num_timesteps = self.last_eval_step = int(self.model.num_timesteps)
        agent = PPOAgent(self.model, self.model.get_vec_normalize_env(), name="training")
        result = evaluate(agent, self.suite, record="none")
        m = result.overall
        for key, value in m.items():
            self.logger.record(f"eval/{key}", value)
        self.logger.dump(self.num_timesteps)
        score = selection_score(m, self.select_by)
        if self.best is None or score > self.best:
            self.best = score
            vecnorm = self.model.get_vec_normalize_env()
            if vecnorm is not None:
                atomic_save_pickle(vecnorm, self.run_dir / "best_model_vecnormalize.pkl")
            atomic_save_model(self.model, self.run_dir / "best_model.zip")
            atomic_write_json(
                self.run_dir / "best.json",
                {"timesteps": self.num_timesteps, **m, "select_by": self.select_by,
                 "score": list(score)},
            )  # fmt: skip
        _append_csv(
            self.run_dir / "evaluations.csv",
            {"timesteps": self.num_timesteps, "time": time.time(), **m},
        )
        self.seconds += time.perf_counter() - start
        return m


def _append_csv(path: Path, row: dict[str, Any]) -> None:
    new = not path.is_file() or path.stat().st_size == 0
    with path.open("a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


EPISODE_FIELDS = ("timesteps", "env", "return", "length", "success", "cross_track_rms",
                  "collision", "wall_time")  # fmt: skip


class EpisodeLogCallback(BaseCallback):
    """Append every finished training episode to ``episodes.csv`` (the learning curve).

    Columns: ``timesteps`` (model steps when it ended), ``env``, ``return``, ``length``,
    ``success`` (1/0, empty if the env reports none), ``cross_track_rms`` [m] (empty if none),
    ``collision``, ``wall_time`` [s since the epoch]. On resume rows past the checkpoint's step
    count (written after it, then lost) are dropped first, so the curve has no duplicates.
    """

    def __init__(self, path: Path, resume_from: int | None = None) -> None:
        super().__init__()
        self.path = path
        if resume_from is not None and path.is_file():
            truncate_after(path, resume_from)
        self._fh: Any = None
        self._writer: Any = None
        self._cte2: list[float] = []  # per env: sum of squared cross-track errors [m^2]
        self._n: list[int] = []  # and their count

    def _on_training_start(self) -> None:
        new = not self.path.is_file() or self.path.stat().st_size == 0
        self._fh = self.path.open("a", newline="")
        self._writer = csv.writer(self._fh)
        if new:
            self._writer.writerow(EPISODE_FIELDS)
        n = self.training_env.num_envs
        self._cte2 = [0.0] * n
        self._n = [0] * n

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        cte2, count = self._cte2, self._n
        for i, info in enumerate(infos):
            cte = info.get("cross_track_error")
            if cte is not None:
                cte2[i] += cte * cte
                count[i] += 1
        for i in np.flatnonzero(self.locals["dones"]):
            info = infos[i]
            if "episode" in info:
                ep = info["episode"]
                success = info.get("is_success")
                coll = info.get("collision")
                rms = math.sqrt(cte2[i] / count[i]) if count[i] else ""
                self._writer.writerow(
                    [
                        self.num_timesteps,
                        int(i),
                        float(ep["r"]),
                        int(ep["l"]),
                        "" if success is None else int(bool(success)),
                        rms,
                        "" if coll is None else int(bool(coll)),
                        round(time.time(), 3),
                    ]
                )
                cte2[i] = 0.0
                count[i] = 0
        return True

    def _on_rollout_end(self) -> None:
        self.flush()

    def _on_training_end(self) -> None:
        self.close()

    def flush(self) -> None:
        if self._fh is not None:
            self._fh.flush()
            os.fsync(self._fh.fileno())

    def close(self) -> None:
        if self._fh is not None:
            self.flush()
            self._fh.close()
            self._fh = None


def truncate_after(path: Path, steps: int, column: str = "timesteps") -> None:
    """Drop the rows of a CSV whose ``column`` (a step count) is greater than ``steps``.

    A row that a killed process left half-written (the last line without its newline, a row
    with the wrong number of fields, an unparsable step count) is dropped too, so rows
    appended after a resume start on a line of their own.
    """
    if not path.is_file():
        return
    with path.open(newline="") as fh:
        text = fh.read()
    torn = bool(text) and not text.endswith("\n")
    if torn:
        text = text[: text.rfind("\n") + 1]  # the half-written last line goes
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows:
        if torn:
            atomic_write_text(path, "")
        return
    head, body = rows[0], rows[1:]
    if column not in head:
        if torn:
            atomic_write_text(path, text)
        return
    col = head.index(column)

    def keep_row(r: list[str]) -> bool:
        if len(r) != len(head):
            return False
        if not r[col]:
            return True
        try:
            return int(float(r[col])) <= steps
        except ValueError:
            return False

    keep = [r for r in body if keep_row(r)]
    if len(keep) == len(body) and not torn:
        return
    buf = io.StringIO()
    csv.writer(buf).writerows([head, *keep])
    atomic_write_text(path, buf.getvalue())


class ResumableCSVOutputFormat(CSVOutputFormat):
    """SB3's CSV logger (``progress.csv``) that appends to an existing file on resume."""

    def __init__(self, filename: str) -> None:
        path = Path(filename)
        if path.is_file() and path.stat().st_size > 0:
            self.file = path.open("r+")
            header = self.file.readline().rstrip("\n")
            self.keys = header.split(",") if header else []
            self.file.seek(0, os.SEEK_END)
        else:
            self.file = path.open("w+")
            self.keys = []
        self.separator = ","
        self.quotechar = '"'

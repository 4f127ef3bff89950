"""Why the return moves: the reward terms and the localisation error, logged beside SB3's
``rollout/ep_rew_mean`` (TensorBoard ``tb/``, ``progress.csv``).

:class:`EpisodeTermsCallback` sums ``info["reward_terms"]`` over each training episode and
averages ``info["localisation_error"]`` [m] over its steps. At the end of every rollout it
records, over the last ``stats_window_size`` finished episodes (the window of SB3's
``ep_rew_mean``, 100 by default):

- ``reward_terms/<name>``: the mean per-episode sum of that term; the terms add up to
  ``rollout/ep_rew_mean`` (the Monitor's return is the sum of the rewards, and the reward is
  the sum of its terms);
- ``localisation/error_mean`` [m]: the mean of the episodes' mean localisation error;
- ``localisation/error_max`` [m]: the mean of the episodes' largest localisation error.

An env that reports neither key (not a mobrob_gym env) logs nothing.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["EpisodeTermsCallback"]


class EpisodeTermsCallback(BaseCallback):
    """Per-episode reward terms and localisation error -> SB3's logger (module docstring)."""

    def __init__(self, window: int | None = None) -> None:
        super().__init__()
        self.window = window
        # per env, plain lists (indexing a numpy array per env and step costs more)
        self._sums: list[dict[str, float]] = []
        self._loc_sum: list[float] = []
        self._loc_max: list[float] = []
        self._steps: list[int] = []
        self.episodes: deque[dict[str, float]] = deque()

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        size = self.window or int(getattr(self.model, "_stats_window_size", 100))
        self.episodes = deque(maxlen=size)
        self._sums = [{} for _ in range(n)]
        self._loc_sum = [0.0] * n
        self._loc_max = [0.0] * n
        self._steps = [0] * n

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        loc_sum, loc_max, steps = self._loc_sum, self._loc_max, self._steps
        for i, info in enumerate(infos):
            terms = info.get("reward_terms")
            if terms is not None:
                sums = self._sums[i]
                get = sums.get
                for name, value in terms.items():
                    sums[name] = get(name, 0.0) + value
            err = info.get("localisation_error")
            if err is not None:
                loc_sum[i] += err
                if err > loc_max[i]:
                    loc_max[i] = err
                steps[i] += 1
        for i in np.flatnonzero(self.locals["dones"]):
            record = {f"reward_terms/{k}": float(v) for k, v in self._sums[i].items()}
            if steps[i]:
                record["localisation/error_mean"] = float(loc_sum[i]) / steps[i]
                record["localisation/error_max"] = float(loc_max[i])
            if record:
                self.episodes.append(record)
            self._sums[i] = {}
            loc_sum[i] = loc_max[i] = 0.0
            steps[i] = 0
        return True

    def means(self) -> dict[str, float]:
        """The window's mean of every logged key (a key missing in an episode counts 0 for
        the terms: a term that never fired in it)."""
        keys = sorted({k for ep in self.episodes for k in ep})
        out = {}
        for key in keys:
            vals = [ep.get(key) for ep in self.episodes]
            if key.startswith("reward_terms/"):
                out[key] = float(np.mean([v or 0.0 for v in vals]))
            else:
                out[key] = float(np.mean([v for v in vals if v is not None]))
        return out

    def _on_rollout_end(self) -> None:
        for key, value in self.means().items():
            self.logger.record(key, value)

"""Model-selection rules for the held-out evaluation while training (``mobrob: {select_by:
...}`` in a PPO config): which validation metrics a checkpoint's score compares, in order.

Kept apart from :mod:`agents.callbacks` (which imports stable-baselines3) so that
:mod:`agents.ppo_config` validates the key without importing torch.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["DEFAULT_SELECT_BY", "SELECT_RULES", "check_select_by", "selection_score"]

#: Model-selection rules (``mobrob: {select_by: ...}``): the metrics a validation score
#: compares, in order; a lower-is-better metric enters negated. ``success_xte``, the default,
#: is the leaderboard's order; ``success_return`` breaks success ties by the mean return.
SELECT_RULES: dict[str, tuple[tuple[str, int], ...]] = {
    "success_xte": (("success_rate", 1), ("cross_track_rms", -1)),
    "success_return": (("success_rate", 1), ("mean_return", 1)),
}
DEFAULT_SELECT_BY = "success_xte"


def check_select_by(value: Any, where: str = "mobrob.select_by") -> str:
    """``value`` if it names a rule of :data:`SELECT_RULES`, else a ValueError naming the key."""
    if not isinstance(value, str) or value not in SELECT_RULES:
        raise ValueError(
            f"{where} must be one of {', '.join(SELECT_RULES)} (the model-selection rule: "
            f"success rate, then lower cross-track RMS or higher mean return), got {value!r}"
        )
    return value


def selection_score(metrics: Mapping[str, float], select_by: str) -> tuple[float, ...]:
    """The validation score of ``metrics`` under the rule ``select_by`` (higher is better)."""
    return tuple(sign * float(metrics[key]) for key, sign in SELECT_RULES[select_by])

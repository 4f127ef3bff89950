"""MCL's compiled method paths against the numpy code they replace, float for float."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.localisation import MclConfig
from mobrob_gym.localisation.belief import summarise
from mobrob_gym.localisation.mcl import MonteCarloLocaliser


def _clouds(rng: np.random.Generator, n: int, modes: int) -> np.ndarray:
    """``modes`` clusters of particles over a 10 m x 8 m room, headings anywhere."""
    centres = rng.uniform((0.5, 0.5, -math.pi), (9.5, 7.5, math.pi), (modes, 3))
    pick = rng.integers(0, modes, n)
    p = centres[pick] + rng.normal(0.0, (0.3, 0.3, 0.4), (n, 3))
    p[:, 2] = (p[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return p


@pytest.mark.parametrize("seed", range(12))
def test_the_compiled_summary_is_belief_summarise(room, diff_model, seed: int) -> None:
    rng = np.random.default_rng(seed)
    loc = MonteCarloLocaliser(diff_model, room, None, MclConfig(), rng)
    cfg = loc.config
    n = int(rng.integers(5, 600))
    for modes in (1, 2, 3, 6):
        p = _clouds(rng, n, modes)
        w = rng.random(n) ** 4
        if seed % 3 == 0:
            w[rng.random(n) < 0.7] = 0.0  # many zero weights: the cluster may hold none
            w[0] = 1.0
        loc.load_belief(p, w)
        want_pose, want_cov, _ = summarise(
            loc.particles, loc.weights, loc._bounds(), cfg.cluster_radius, cfg.cluster_heading
        )
        pose, cov = loc._summary()
        assert np.array_equal(pose, want_pose), (modes, pose - want_pose)
        assert np.array_equal(cov, want_cov)

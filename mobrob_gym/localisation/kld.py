"""KLD-sampling (Fox 2003, "Adapting the sample size in particle filters through KLD-sampling").

The number of particles needed so that, with probability ``1 - delta``, the KL divergence
between the sample-based and the true (binned) posterior stays below ``epsilon``, when the
samples fall into ``k`` histogram bins, is (Wilson-Hilferty approximation of the chi-square
quantile, ``z`` the upper ``1 - delta`` standard-normal quantile)::

    n(k) = (k - 1) / (2 epsilon) * (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3

Fox draws samples one by one and stops once ``n >= n(k)`` for the ``k`` bins occupied so far.
:func:`kld_resample` does exactly that, vectorised: it draws a batch of candidates with the
configured resampler, puts them in random order (so every prefix is a fair sample), counts the
distinct bins of every prefix at once (``np.unique`` on integer bin codes of (x, y, theta) ->
first occurrences -> cumulative sum) and keeps the shortest prefix that satisfies the bound,
clipped to ``[n_min, n_max]``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from statistics import NormalDist

import numpy as np

from mobrob_gym.angles import wrap_angle

__all__ = ["bin_codes", "kld_bound", "kld_resample", "occupied_bins", "upper_quantile"]

_OFF = 1 << 20


@functools.lru_cache(maxsize=64)
def upper_quantile(delta: float) -> float:
    """``z`` with ``P(Z > z) = delta`` for a standard normal ``Z`` (the standard library's
    ``NormalDist``, not scipy.stats: importing that costs over a second; cached, as every MCL
    built at an env reset asks for the same ``delta``)."""
    return NormalDist().inv_cdf(1.0 - delta)


def kld_bound(k: np.ndarray | int, epsilon: float, z: float) -> np.ndarray:
    """Fox's required sample count for ``k`` occupied bins (1 for ``k <= 1``), float."""
    k = np.asarray(k, dtype=np.float64)
    km1 = np.maximum(k - 1.0, 1.0)
    a = 2.0 / (9.0 * km1)
    n = km1 / (2.0 * epsilon) * (1.0 - a + np.sqrt(a) * z) ** 3
    return np.where(k > 1.0, n, 1.0)


def bin_codes(particles: np.ndarray, bin_xy: float, bin_theta: float) -> np.ndarray:
    """One int64 code per particle for its (x, y, theta) histogram bin."""
    ix = np.floor(particles[:, 0] / bin_xy).astype(np.int64) + _OFF
    iy = np.floor(particles[:, 1] / bin_xy).astype(np.int64) + _OFF
    it = np.floor((wrap_angle(particles[:, 2]) + math.pi) / bin_theta).astype(np.int64)
    return (ix << 42) | (iy << 21) | it


def occupied_bins(particles: np.ndarray, bin_xy: float, bin_theta: float) -> int:
    """Number of distinct (x, y, theta) bins the particles occupy."""
    return int(np.unique(bin_codes(particles, bin_xy, bin_theta)).size)


def kld_resample(
    particles: np.ndarray,
    weights: np.ndarray,
    rng: np.random.Generator,
    resampler: Callable[..., np.ndarray],
    *,
    n_min: int,
    n_max: int,
    epsilon: float,
    z: float,
    bin_xy: float,
    bin_theta: float,
) -> np.ndarray:
    """Indexes of the new particle set; its size adapts by the KLD bound (module docstring)."""
    n_try = min(n_max, max(n_min, 2 * particles.shape[0]))
    while True:
        cand = resampler(weights, rng, n=n_try)
        cand = cand[rng.permutation(n_try)]
        _, first = np.unique(bin_codes(particles[cand], bin_xy, bin_theta), return_index=True)
        new_bin = np.zeros(n_try, dtype=bool)
        new_bin[first] = True
        need = np.maximum(kld_bound(np.cumsum(new_bin), epsilon, z), n_min)
        enough = np.arange(1, n_try + 1) >= need
        if enough.any():
            return cand[: int(np.argmax(enough)) + 1]
        if n_try >= n_max:
            return cand
        n_try = n_max

"""Augmented MCL's injection draws in pools (``injection_pool``, ``slot_pool``; v1's
realistic preset): the same distribution as the per-injection draws, other draws."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from scipy import stats

from mobrob_gym.localisation import LocaliserConfig, MclConfig, make_localiser
from mobrob_gym.localisation.mcl_kernels import floyd_subset
from mobrob_gym.localisation.resampling import distinct_indexes


def _mcl(room, scanner, model, seed: int, **mcl):
    cfg = LocaliserConfig(mcl=MclConfig(**mcl))
    loc = make_localiser("mcl", model, room, scanner, cfg, np.random.default_rng(seed))
    loc.reset((5.0, 4.0, 0.0), (0.02, 0.02, 0.01))
    return loc


def test_floyd_subset_is_distinct_indexes_small_branch_int_for_int() -> None:
    """The kernel gives the very ints of ``distinct_indexes`` (k <= 16) on the same uniforms,
    ties and the top boundary included."""
    for seed in range(200):
        n = 1 + seed % 40
        k = 1 + seed % min(n, 16)
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        want = distinct_indexes(a, n, k)
        out = np.empty(k, dtype=np.int64)
        floyd_subset(b.random(k), n, out)
        assert np.array_equal(out, want), (n, k)
    out = np.empty(3, dtype=np.int64)
    floyd_subset(np.array([1.0 - 1e-17, 0.0, 0.0]), 3, out)  # int(r * top) clipped to top - 1
    assert sorted(out.tolist()) == [0, 1, 2]


def test_pooled_slots_are_a_uniform_random_subset(room, scanner, diff_model) -> None:
    """``_injection`` with a slot pool: every 2-subset of range(5) equally likely (chi-square),
    the slots distinct, the pool served in order and refilled when short."""
    loc = _mcl(room, scanner, diff_model, 0, slot_pool=64)
    subsets: Counter = Counter()
    draws = 20_000
    for _ in range(draws):
        before = loc._slot_next
        slots, rows = loc._injection(5, 2)
        assert slots.dtype == np.int64 and len(set(slots.tolist())) == 2
        assert loc._slot_next == (before + 2 if before + 2 <= 64 else 2)
        assert rows.shape == (2, 3)
        subsets[tuple(sorted(slots.tolist()))] += 1
    assert len(subsets) == 10  # C(5, 2)
    _, p = stats.chisquare(np.array(list(subsets.values())))
    assert p > 1e-4
    big, _ = loc._injection(300, 40)  # beyond distinct_indexes's Floyd branch
    assert len(set(big.tolist())) == 40 and 0 <= big.min() and big.max() < 300


def test_slot_marginals_match_distinct_indexes(room, scanner, diff_model) -> None:
    """Each index of range(300) is replaced with probability k / n under both schemes (k = 25,
    v1's typical injection): the pooled Floyd slots and ``rng.choice``'s, within sampling
    error (chi-square of the counts, and the two count vectors against each other)."""
    loc = _mcl(room, scanner, diff_model, 1, slot_pool=4096)
    rng = np.random.default_rng(2)
    n, k, trials = 300, 25, 4000
    pooled, per = np.zeros(n), np.zeros(n)
    for _ in range(trials):
        pooled[loc._injection(n, k)[0]] += 1
        per[distinct_indexes(rng, n, k)] += 1
    for counts in (pooled, per):
        assert stats.chisquare(counts).pvalue > 1e-4
    table = np.vstack([pooled, per])
    assert stats.chi2_contingency(table).pvalue > 1e-4


def test_a_large_pose_pool_draws_the_free_space_law(room, scanner, diff_model) -> None:
    """Poses from a 1,024-pose pool and from 64-pose pools: free, headings uniform on
    [-pi, pi), and x, y, heading each with the same distribution (two-sample KS)."""
    big = _mcl(room, scanner, diff_model, 3, injection_pool=1024)
    small = _mcl(room, scanner, diff_model, 4)
    a = np.concatenate([big._injected_poses(25) for _ in range(160)])
    b = np.concatenate([small._injected_poses(25) for _ in range(160)])
    assert big._pool.shape == (1024, 3) and small._pool.shape == (64, 3)
    assert np.unique(a, axis=0).shape[0] == a.shape[0]  # no pose handed out twice
    assert room.is_free(a[:, :2], MclConfig().free_space_clearance).all()
    assert np.all((a[:, 2] >= -np.pi) & (a[:, 2] < np.pi))
    assert stats.kstest(a[:, 2], stats.uniform(-np.pi, 2 * np.pi).cdf).pvalue > 1e-4
    for c in range(3):
        assert stats.ks_2samp(a[:, c], b[:, c]).pvalue > 1e-4
    big.reset((5.0, 4.0, 0.0), (0.02, 0.02, 0.01))
    assert big._pool.shape[0] == 0 and big._slot_u.shape[0] == 0


def test_pooled_injection_keeps_same_seed_same_run(room, scanner, diff_model) -> None:
    """Two filters with the same seed and pools inject the same poses into the same slots."""
    runs = []
    for _ in range(2):
        loc = _mcl(room, scanner, diff_model, 5, injection_pool=1024, slot_pool=4096)
        got = []
        for _ in range(40):
            loc._log_slow, loc._log_fast = 0.0, np.log(0.9)  # 10 % of 300: 30 particles
            assert loc.resample_if_due() and loc.last_injected == 30
            got.append(loc.particles.copy())
        runs.append(np.stack(got))
    assert np.array_equal(runs[0], runs[1])


def test_pool_sizes_are_validated_by_name() -> None:
    with pytest.raises(ValueError, match="injection_pool"):
        MclConfig(injection_pool=0)
    with pytest.raises(ValueError, match="slot_pool"):
        MclConfig(slot_pool=-1)
    with pytest.raises(ValueError, match="slot_pool"):
        MclConfig(slot_pool=2.0)


def test_v1_pools_injection_and_v0_keeps_its_draws() -> None:
    """v1's realistic preset pools the injection's draws; v0 keeps 64 poses and per-injection
    slots (its frozen episodes depend on them)."""
    import gymnasium as gym

    import mobrob_gym  # noqa: F401  (registers the ids)

    pools = {}
    for version in ("v0", "v1"):
        env = gym.make(f"mobrob_gym/PathFollow-{version}")
        mcl = env.unwrapped.config.localiser.mcl
        pools[version] = (mcl.injection_pool, mcl.slot_pool)
        env.close()
    assert pools == {"v0": (64, 0), "v1": (1024, 4096)}

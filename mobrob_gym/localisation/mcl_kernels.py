"""Compiled inner loops of MCL (``mobrob_gym.jit.kernel``): one pass over the particles each.

Each replaces a chain of small numpy calls whose cost was mostly call overhead at N = 300
(``benchmarks/bench_mcl.py``). Every kernel has a numpy reference that a test compares it with
(``tests/localisation/test_mcl_kernels.py``; the table in docs/ARCHITECTURE.md, "Kernels"):

- :func:`scan_loglik` -- the scan model's sum over beams of the likelihood-field table at
  each particle's beam end points (reference: the ``(N, B)`` numpy expression);
  :func:`scan_loglik_ranges` picks the beams with a return and their end points first; both
  read the scan model through :class:`ScanTables` (handed over as a plain tuple, named again
  inside: see :mod:`~mobrob_gym.paths.path_kernels` for why);
- :func:`combine_normalise` -- ``logw = prior + beta * ll`` normalised (logsumexp), the
  weights, their ESS and the log of the weighted mean likelihood;
- :func:`weighted_mean_pose`, :func:`second_moment` -- :mod:`belief`'s summaries (both at
  once: :func:`pose_stats`);
- :func:`systematic_pick` -- systematic resampling's search (``np.searchsorted`` on the
  cumulative weights, side right); :func:`systematic_gather` the resampled rows themselves;
- :func:`floyd_subset` -- a uniformly random k-subset by Floyd's algorithm from k uniforms
  (augmented MCL's replaced slots; reference: ``resampling.distinct_indexes``'s small-k branch).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mobrob_gym.jit import inline_kernel, kernel

__all__ = [
    "ScanTables",
    "beam_skip_table",
    "beam_sum",
    "cluster_summary",
    "combine_normalise",
    "converged_count",
    "floyd_subset",
    "pose_stats",
    "scan_loglik",
    "scan_loglik_ranges",
    "second_moment",
    "systematic_gather",
    "systematic_pick",
    "used_beam_points",
    "weighted_mean_pose",
]


class ScanTables(NamedTuple):
    """The scan model as its kernels read it: the beams (B of them) and the likelihood field's
    grid (``nx`` x ``ny`` cells of side ``1 / inv_res`` from ``(x0, y0)``)."""

    cos_b: np.ndarray  # (B,) cosines of the beam angles (robot frame) [-]
    sin_b: np.ndarray  # (B,) sines [-]
    max_range: float  # readings at or beyond it carry no end point [m]
    end_x: np.ndarray  # (B,) scratch: the used beams' end points, robot frame [m]
    end_y: np.ndarray  # (B,) scratch [m]
    x0: float  # the grid's lower-left corner [m]
    y0: float  # [m]
    inv_res: float  # 1 / cell side [1/m]
    nx: int  # cells along x [-]
    ny: int  # cells along y [-]
    table: np.ndarray  # flat float32 (ny * nx,) per-beam log-likelihood, index iy * nx + ix


@kernel
def scan_loglik(p, bx, by, scan, out):  # pragma: no cover - compiled
    """``out[i] = sum_b table[iy * nx + ix]`` at particle ``i``'s beam end points.

    ``p`` (N, 3) poses [m, m, rad]; ``bx``, ``by`` (B,) the used beams' end points in the
    robot frame [m]; ``scan`` the :class:`ScanTables` (its grid and table; its beams are not
    read); ``out`` (N,) float64. Cell indexes are the truncated grid coordinates, each
    clamped into the grid (an end point off the grid, or NaN, reads a border cell: such a
    particle is far outside the map's bounds anyway).
    """
    t = ScanTables(*scan)
    cells = np.empty(bx.shape[0], dtype=np.int64)
    for i in range(p.shape[0]):
        out[i] = beam_sum(p[i, 0], p[i, 1], math.cos(p[i, 2]), math.sin(p[i, 2]), bx, by, t, cells)


@inline_kernel
def beam_sum(x, y, c, s, bx, by, scan, cells):  # pragma: no cover - compiled
    """One pose's sum of ``scan.table`` at the beam end points ``bx``, ``by`` (B,) [m] (robot
    frame) seen from ``(x, y)`` [m] with heading cosine ``c`` and sine ``s``:
    :func:`scan_loglik`'s inner loop (the grid and clamping as described there; ``scan`` a
    :class:`ScanTables`, ``cells`` (B,) int64 scratch).

    Two passes, the cell indexes first (branch-free clamps, which the compiler vectorises),
    then the table reads summed in beam order: the same sum as one pass.
    """
    x0 = scan.x0
    y0 = scan.y0
    inv_res = scan.inv_res
    nx = scan.nx
    table = scan.table
    xmax = nx - 1.0
    ymax = scan.ny - 1.0
    gx0 = (x - x0) * inv_res
    gy0 = (y - y0) * inv_res
    nb = bx.shape[0]
    for b in range(nb):
        gx = gx0 + (c * bx[b] - s * by[b]) * inv_res
        gy = gy0 + (s * bx[b] + c * by[b]) * inv_res
        gx = gx if gx > 0.0 else 0.0  # NaN too
        gx = gx if gx < xmax else xmax
        gy = gy if gy > 0.0 else 0.0
        gy = gy if gy < ymax else ymax
        cells[b] = int(gy) * nx + int(gx)
    acc = 0.0
    for b in range(nb):
        acc += np.float64(table[cells[b]])  # float64 sums, also without the JIT
    return acc


@kernel
def used_beam_points(r, scan):  # pragma: no cover - compiled
    """The end points ``(r cos, r sin)`` [m] of the beams with a return (``0 <= r[j] <
    max_range``, not NaN) into ``scan.end_x``, ``scan.end_y`` (a :class:`ScanTables`);
    returns how many."""
    t = ScanTables(*scan)
    nb = 0
    for j in range(r.shape[0]):
        rj = r[j]
        if rj >= 0.0 and rj < t.max_range:
            t.end_x[nb] = rj * t.cos_b[j]
            t.end_y[nb] = rj * t.sin_b[j]
            nb += 1
    return nb


@kernel
def scan_loglik_ranges(p, r, scan, out):  # pragma: no cover - compiled
    """:func:`scan_loglik` of the beams with a return: beam ``j`` is used when ``0 <= r[j] <
    max_range`` (not NaN); its end point ``(r cos, r sin)`` [m] goes to the scratch
    ``end_x``, ``end_y`` of ``scan`` (:class:`ScanTables`); returns the number used (0:
    ``out`` is all zeros)."""
    t = ScanTables(*scan)
    nb = used_beam_points(r, t)
    scan_loglik(p, t.end_x[:nb], t.end_y[:nb], t, out)
    return nb


@kernel
def combine_normalise(prior, ll, beta, logw, w):  # pragma: no cover - compiled
    """``logw = prior + beta * ll`` normalised to log-sum 0, ``w = exp(logw)``.

    Returns ``(log_total, ess)``: the log of ``sum(exp(prior + beta ll))`` (the weighted mean
    likelihood when ``prior`` is normalised) and ``1 / sum(w^2)``; ``(-inf, 0)`` without any
    finite entry (``logw`` and ``w`` are then left unnormalised).
    """
    n = prior.shape[0]
    top = -math.inf
    for i in range(n):
        v = prior[i] + beta * ll[i]
        logw[i] = v
        if v > top:
            top = v
    if not (top > -math.inf and top < math.inf):
        return -math.inf, 0.0
    total = 0.0
    for i in range(n):
        e = math.exp(logw[i] - top)
        w[i] = e
        total += e
    log_total = top + math.log(total)
    inv = 1.0 / total
    sq = 0.0
    for i in range(n):
        logw[i] -= log_total
        wi = w[i] * inv
        w[i] = wi
        sq += wi * wi
    return log_total, 1.0 / sq


@kernel
def weighted_mean_pose(p, w, out):  # pragma: no cover - compiled
    """``out`` (3,) = weighted mean x, y and the circular mean heading of ``p`` (N, 3)."""
    total = 0.0
    sx = 0.0
    sy = 0.0
    ss = 0.0
    sc = 0.0
    for i in range(p.shape[0]):
        wi = w[i]
        total += wi
        sx += wi * p[i, 0]
        sy += wi * p[i, 1]
        ss += wi * math.sin(p[i, 2])
        sc += wi * math.cos(p[i, 2])
    out[0] = sx / total
    out[1] = sy / total
    out[2] = math.atan2(ss, sc)


@kernel
def second_moment(p, w, about, cov):  # pragma: no cover - compiled
    """``cov`` (3, 3) = weighted second moment of ``p`` about ``about`` (heading wrapped)."""
    two_pi = 2.0 * math.pi
    acc = np.zeros(6)
    total = 0.0
    for i in range(p.shape[0]):
        wi = w[i]
        dx = p[i, 0] - about[0]
        dy = p[i, 1] - about[1]
        dt = (p[i, 2] - about[2] + math.pi) % two_pi - math.pi
        total += wi
        acc[0] += wi * dx * dx
        acc[1] += wi * dx * dy
        acc[2] += wi * dx * dt
        acc[3] += wi * dy * dy
        acc[4] += wi * dy * dt
        acc[5] += wi * dt * dt
    inv = 1.0 / total
    cov[0, 0] = acc[0] * inv
    cov[0, 1] = cov[1, 0] = acc[1] * inv
    cov[0, 2] = cov[2, 0] = acc[2] * inv
    cov[1, 1] = acc[3] * inv
    cov[1, 2] = cov[2, 1] = acc[4] * inv
    cov[2, 2] = acc[5] * inv


@kernel
def pose_stats(p, w, mean, cov):  # pragma: no cover - compiled
    """:func:`weighted_mean_pose` into ``mean`` (3,), then :func:`second_moment` about it
    into ``cov`` (3, 3): one call instead of two."""
    weighted_mean_pose(p, w, mean)
    second_moment(p, w, mean, cov)


@kernel
def systematic_pick(w, u, out):  # pragma: no cover - compiled
    """Systematic resampling's indexes ``out`` (n,) for weights ``w`` (n,) (any positive sum)
    and one ``u`` in [0, 1): index ``j`` is the first ``i`` with ``cumsum(w)[i] / sum(w) > (u +
    j) / n`` (the last index where round-off leaves none)."""
    n = w.shape[0]
    if n == 0:
        return
    total = 0.0
    for i in range(n):
        total += w[i]
    inv = 1.0 / total
    i = 0
    cum = w[0] * inv
    for j in range(out.shape[0]):
        pos = (u + j) / n
        while cum <= pos and i < n - 1:
            i += 1
            cum += w[i] * inv
        out[j] = i


@kernel
def systematic_gather(p, w, u, out):  # pragma: no cover - compiled
    """``out[j] = p[i_j]`` (rows) for the indexes ``i_j`` of :func:`systematic_pick` (``w``,
    ``u``): the resampled particle set in one call."""
    idx = np.empty(out.shape[0], dtype=np.int64)
    systematic_pick(w, u, idx)
    for j in range(out.shape[0]):
        for c in range(p.shape[1]):
            out[j, c] = p[idx[j], c]


@kernel
def floyd_subset(r, n, out):  # pragma: no cover - compiled
    """``out`` (k,) distinct indexes, a uniformly random k-subset of ``range(n)`` (k <= n), by
    Floyd's algorithm on the uniforms ``r`` (k,) in [0, 1): step ``j`` takes ``t = min(int(r[j]
    top), top - 1)`` uniform in ``range(top)``, ``top = n - k + 1 + j``, or ``top - 1`` where
    ``t`` was taken before (``resampling.distinct_indexes``'s small-k branch, the same ints)."""
    k = out.shape[0]
    for j in range(k):
        top = n - k + 1 + j
        t = int(r[j] * top)
        if t > top - 1:
            t = top - 1
        for m in range(j):
            if out[m] == t:
                t = top - 1
                break
        out[j] = t


@kernel
def first_free(
    p, need, grid, x0, y0, inv_h, nx, ny, bounds, edges, slope, walls, inv_ee, clearance, ok
):  # pragma: no cover - compiled
    """Free-space test of points ``p`` (M, 2) in order until ``need`` are free.

    ``ok[i]`` (M,) is set for the points tested; returns ``cut``, the number tested (``M`` when
    fewer than ``need`` are free). A point is first looked up in the classification ``grid``
    (flat int8, ``iy * nx + ix``; 1 free, 0 blocked, 2 unknown; origin ``x0``, ``y0``, inverse
    cell side ``inv_h``), out of ``bounds`` (xmin, ymin, xmax, ymax) it is blocked; an unknown
    one gets :class:`~mobrob_gym.localisation.free_space.FreeSpaceSampler`'s exact test: inside
    the region (even-odd crossings of ``edges`` (E, 4) with precomputed ``slope`` (E,); no
    edges: everywhere) and farther than ``clearance`` [m] from every wall (``walls`` (W, 4)
    ``[x, y, ex, ey]`` start and direction, ``inv_ee`` (W,) their inverse squared length).
    """
    m = p.shape[0]
    found = 0
    for i in range(m):
        x = p[i, 0]
        y = p[i, 1]
        free = False
        if x > bounds[0] and x < bounds[2] and y > bounds[1] and y < bounds[3]:
            ix = min(max(int((x - x0) * inv_h), 0), nx - 1)
            iy = min(max(int((y - y0) * inv_h), 0), ny - 1)
            state = grid[iy * nx + ix]
            if state == 1:
                free = True
            elif state == 2:
                inside = True
                if edges.shape[0]:
                    crossings = 0
                    for k in range(edges.shape[0]):
                        if (edges[k, 1] > y) != (edges[k, 3] > y) and x < edges[k, 0] + (
                            y - edges[k, 1]
                        ) * slope[k]:
                            crossings += 1
                    inside = crossings % 2 == 1
                if inside and walls.shape[0]:
                    best = math.inf
                    for k in range(walls.shape[0]):
                        wx = x - walls[k, 0]
                        wy = y - walls[k, 1]
                        t = (wx * walls[k, 2] + wy * walls[k, 3]) * inv_ee[k]
                        t = min(max(t, 0.0), 1.0)
                        dx = wx - t * walls[k, 2]
                        dy = wy - t * walls[k, 3]
                        d2 = dx * dx + dy * dy
                        if d2 < best:
                            best = d2
                    inside = math.sqrt(best) > clearance
                free = inside
        ok[i] = free
        if free:
            found += 1
            if found >= need:
                return i + 1
    return m


@kernel
def cluster_summary(p, w, xmin, ymin, nx, ny, cell, pose, cov):  # pragma: no cover - compiled
    """:func:`~mobrob_gym.localisation.belief.summarise`'s multimodal branch in one pass, the
    same floats: the heaviest cluster's mask (:func:`~mobrob_gym.localisation.belief.
    heaviest_cluster` on the grid of ``nx`` x ``ny`` cells of side ``cell`` [m] from ``(xmin,
    ymin)``, which the caller works out as that function does), then, when the mask holds a
    positive weight, the weighted mean pose of its particles into ``pose`` (3,) and the second
    moment of all particles about it into ``cov`` (3, 3); returns whether it did (else
    ``pose`` and ``cov`` are untouched). Weights are non-negative, so "a positive weight" is
    "``w[mask].sum() > 0``"."""
    n = p.shape[0]
    two_pi = 2 * math.pi
    ix = np.empty(n, dtype=np.int64)
    iy = np.empty(n, dtype=np.int64)
    hist = np.zeros((ny + 2, nx + 2))
    for i in range(n):
        a = int((p[i, 0] - xmin) / cell)
        b = int((p[i, 1] - ymin) / cell)
        a = min(max(a, 0), nx - 1)
        b = min(max(b, 0), ny - 1)
        ix[i] = a
        iy[i] = b
        hist[b + 1, a + 1] += w[i]
    best = -math.inf
    bx = 0
    by = 0
    for r in range(ny):  # the separable 3 x 3 box sum, argmax's first maximum
        for c in range(nx):
            v0 = (hist[r, c] + hist[r + 1, c]) + hist[r + 2, c]
            v1 = (hist[r, c + 1] + hist[r + 1, c + 1]) + hist[r + 2, c + 1]
            v2 = (hist[r, c + 2] + hist[r + 1, c + 2]) + hist[r + 2, c + 2]
            v = (v0 + v1) + v2
            if v > best:
                best = v
                bx = c
                by = r
    nb = 12  # belief._HEADING_BINS
    scale = nb / two_pi
    hh = np.zeros(nb)
    members = np.empty(n, dtype=np.bool_)
    for i in range(n):
        m = abs(ix[i] - bx) <= 1 and abs(iy[i] - by) <= 1
        members[i] = m
        if m:
            k = int(((p[i, 2] + math.pi) % two_pi) * scale)
            hh[min(k, nb - 1)] += w[i]
    top = -math.inf
    pick = 0
    for k in range(nb):
        v = (hh[(k - 1) % nb] + hh[k]) + hh[(k + 1) % nb]
        if v > top:
            top = v
            pick = k
    width = two_pi / nb
    centre = -math.pi + (pick + 0.5) * width
    half = 1.5 * width
    mask = np.empty(n, dtype=np.bool_)
    any_in = False
    for i in range(n):
        inside = members[i] and abs((p[i, 2] - centre + math.pi) % two_pi - math.pi) <= half
        mask[i] = inside
        any_in = any_in or inside
    if not any_in:
        mask = members
    total = 0.0
    sx = 0.0
    sy = 0.0
    ss = 0.0
    sc = 0.0
    positive = False
    for i in range(n):
        if mask[i]:
            wi = w[i]
            positive = positive or wi > 0.0
            total += wi
            sx += wi * p[i, 0]
            sy += wi * p[i, 1]
            ss += wi * math.sin(p[i, 2])
            sc += wi * math.cos(p[i, 2])
    if not positive:
        return False
    pose[0] = sx / total
    pose[1] = sy / total
    pose[2] = math.atan2(ss, sc)
    second_moment(p, w, pose, cov)
    return True


@kernel
def beam_skip_table(p, c, s, r, scan, distance, skip, table, used):  # pragma: no cover
    """Beam skipping's per-beam pass (:meth:`~mobrob_gym.localisation.scan_model.
    ScanLikelihood.per_beam` and :func:`~mobrob_gym.localisation.scan_model.beam_skip_mask`,
    the same floats): for the particles ``p`` (N, 3) with heading cosines ``c`` and sines
    ``s`` (N,) (numpy's, as ``per_beam`` takes them) and the beams of ``r`` (B,) with a
    return (``0 <= r < max_range``; ``nb`` of them), ``table[i, q]`` (N, >= nb) gets the
    likelihood-field table and the wall ``distance`` (flat, as the table) decides the beams
    ``used[q]`` (>= nb,); ``skip`` is ``(skip_distance [m], threshold [-], error_threshold
    [-])``. Returns ``(nb, n_used)``."""
    t = ScanTables(*scan)
    skip_distance, threshold, error_threshold = skip
    nb = 0
    bx = np.empty(r.shape[0])
    by = np.empty(r.shape[0])
    for j in range(r.shape[0]):
        rj = r[j]
        if rj >= 0.0 and rj < t.max_range:
            bx[nb] = rj * t.cos_b[j]
            by[nb] = rj * t.sin_b[j]
            nb += 1
    n = p.shape[0]
    xmax = t.nx - 1.0
    ymax = t.ny - 1.0
    near = np.zeros(nb, dtype=np.int64)
    for i in range(n):
        ci = c[i]
        si = s[i]
        gx0 = (p[i, 0] - t.x0) * t.inv_res
        gy0 = (p[i, 1] - t.y0) * t.inv_res
        for q in range(nb):
            gx = gx0 + (ci * bx[q] - si * by[q]) * t.inv_res
            gy = gy0 + (si * bx[q] + ci * by[q]) * t.inv_res
            gx = gx if gx > 0.0 else 0.0  # NaN too (nan_to_num, then clip)
            gx = gx if gx < xmax else xmax
            gy = gy if gy > 0.0 else 0.0
            gy = gy if gy < ymax else ymax
            cell = int(gy) * t.nx + int(gx)
            table[i, q] = np.float64(t.table[cell])
            if distance[cell] < skip_distance:
                near[q] += 1
    n_used = 0
    for q in range(nb):
        u = near[q] / n > threshold
        used[q] = u
        if u:
            n_used += 1
    if nb - n_used >= error_threshold * nb:
        for q in range(nb):
            used[q] = True
        n_used = nb
    return nb, n_used


@kernel
def converged_count(p, distance):  # pragma: no cover - compiled
    """How many particles of ``p`` (N, >= 2) lie within ``distance`` [m] of the particles'
    median along x and along y (``np.median(p[:, :2], axis=0)``, the same floats: numba's
    median selects the middle value, or averages the two middle ones as numpy does; NaN when
    a column holds one, as numpy's)."""
    n = p.shape[0]
    med = np.empty(2)
    for a in range(2):
        nan = n == 0
        for i in range(n):
            nan = nan or p[i, a] != p[i, a]
        med[a] = np.nan if nan else np.median(p[:, a])
    count = 0
    for i in range(n):
        if abs(p[i, 0] - med[0]) <= distance and abs(p[i, 1] - med[1]) <= distance:
            count += 1
    return count

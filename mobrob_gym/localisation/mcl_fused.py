"""MCL's whole control step in one compiled call: resample, inject, move, weigh, summarise.

:meth:`MonteCarloLocaliser.step <mobrob_gym.localisation.mcl.MonteCarloLocaliser.step>` runs
what :meth:`~mobrob_gym.localisation.mcl.MonteCarloLocaliser.predict`, ``update`` and
``estimate`` do as one pass of :func:`mcl_step` whenever the configuration allows (see
``step`` there): the same equations on the same random draws. Why: at N = 300 the three
methods spent more time in the Python between a dozen kernel and numpy calls, and in taking
the same particle's sine and cosine five times, than in arithmetic (BENCHMARKS.md, round 4).

The random draws stay in Python, on the localiser's Generator and in the methods' order
(resampling offset, injection pool refill, injected slots, motion noise), because passing a
``numpy.random.Generator`` into a numba function costs about 7 us per call (its unboxing), more
than the draws themselves; the kernel receives the draws.

The phases, as the three methods define them:

1. **Resample** (when ``resample``): systematic pick with offset ``u0`` on the weights ``w``
   (:func:`~mobrob_gym.localisation.mcl_kernels.systematic_gather`), then the injected poses
   ``inj_rows`` (k, 3) into the slots ``inj_idx`` (k,); the prior log-weights are then the
   uniform ``prior`` the caller passes.
2. **Move** (per particle, as :func:`~mobrob_gym.world.kinematics.propagate_noised`): the
   increments ``u + (rel |u| + absolute) z[i]`` through the odometry ``model``; the moved
   heading ``th`` (before wrapping) gives the one cosine and sine that everything below uses.
3. **Weigh** (per particle, as ``update``): the scan term, the likelihood-field table summed at
   the used beams' end points
   (:func:`~mobrob_gym.localisation.mcl_kernels.beam_sum`), when ``r`` has a used beam; the
   GPS term ``((x - gx)^2 + (y - gy)^2) gps_scale + gps_const`` when ``gps`` has 2 entries;
   the compass term ``(cos(th - z) - 1) kappa + kappa_const`` with ``cos(th - z) = cos th cos
   z + sin th sin z`` when ``compass`` is not NaN; then ``logw``, ``w`` from ``prior + ll``
   (:func:`~mobrob_gym.localisation.mcl_kernels.combine_normalise`), unless no term was there.
4. **Summarise** (as belief.py's ``summarise`` on a unimodal belief): the weighted mean (the
   circular mean heading from the stored cosines and sines) into ``mean``, the second moment
   about it (:func:`~mobrob_gym.localisation.mcl_kernels.second_moment`) into ``cov``, and the
   unimodality test (major (x, y) variance <= ``radius2``, heading variance <= ``heading2``).

So the results equal the three methods' to rounding, not bit for bit: a cosine of the heading
before its wrap to [-pi, pi) instead of after, the compass's cosine by the angle-difference
identity (``tests/localisation/test_mcl_fused.py`` compares them). Same seed, same episode
still holds: the env always takes this path when it is allowed.

Returns ``(n_used, log_total, ess, status)``: beams used, the log of the weighted mean
likelihood, the ESS, and ``status``: 0 no measurement term (no weights and no summary made:
the caller keeps the prior weights), 1 unimodal and finite (``mean`` is the pose), 2
multimodal (the caller takes the heaviest cluster), 3 no finite weight or a non-finite
summary (the caller falls back to the methods' handling).
"""

from __future__ import annotations

import math

import numpy as np

from mobrob_gym.jit import kernel
from mobrob_gym.localisation.mcl_kernels import (
    beam_sum,
    combine_normalise,
    second_moment,
    systematic_gather,
    used_beam_points,
)
from mobrob_gym.world.kinematics import noise_std, noised_motion

_PI = math.pi
_TWO_PI = 2.0 * math.pi

__all__ = ["STATUS_MULTIMODAL", "STATUS_NONFINITE", "STATUS_NO_TERMS", "STATUS_UNIMODAL",
           "mcl_step"]  # fmt: skip

STATUS_NO_TERMS, STATUS_UNIMODAL, STATUS_MULTIMODAL, STATUS_NONFINITE = 0, 1, 2, 3


@kernel
def mcl_step(
    p, w, resample, u0, inj_idx, inj_rows, u, z, r, gps, compass, prior, out_p, logw, w_out,
    mean, cov, rel, absolute, model, c0, c1, cos_b, sin_b, max_range, bx, by, x0, y0, inv_res,
    nx, ny, table, gps_scale, gps_const, kappa, kappa_const, scratch, ll, cs, radius2, heading2,
):  # pragma: no cover - compiled  # fmt: skip
    """One MCL control step (see the module docstring): ``p`` (N, 3) and ``w`` (N,) in,
    ``out_p`` (N, 3), ``logw``/``w_out`` (N,), ``mean`` (3,), ``cov`` (3, 3) out; ``scratch``
    (N, 3) holds the resampled set, ``ll`` (N,) the log-likelihood (kept for tempering),
    ``cs`` (N, 2) each particle's heading cosine and sine."""
    src = p
    if resample:
        systematic_gather(p, w, u0, scratch)
        for j in range(inj_idx.shape[0]):
            for c in range(3):
                scratch[inj_idx[j], c] = inj_rows[j, c]
        src = scratch
    std = noise_std(u, rel, absolute)
    nb = used_beam_points(r, cos_b, sin_b, max_range, bx, by) if r.shape[0] > 0 else 0
    scan_x = bx[:nb]
    scan_y = by[:nb]
    cells = np.empty(nb, dtype=np.int64)
    has_gps = gps.shape[0] == 2
    has_compass = not math.isnan(compass)
    cz = math.cos(compass) if has_compass else 0.0
    sz = math.sin(compass) if has_compass else 0.0
    for i in range(out_p.shape[0]):
        x, y, th, ct, st = noised_motion(src[i], z[i], u, std, model, c0, c1)
        out_p[i, 0] = x
        out_p[i, 1] = y
        out_p[i, 2] = (th + _PI) % _TWO_PI - _PI
        cs[i, 0] = ct
        cs[i, 1] = st
        acc = 0.0
        if nb > 0:
            acc = beam_sum(x, y, ct, st, scan_x, scan_y, x0, y0, inv_res, nx, ny, table, cells)
        if has_gps:
            dx = x - gps[0]
            dy = y - gps[1]
            acc = acc + ((dx * dx + dy * dy) * gps_scale + gps_const)
        if has_compass:
            acc = acc + ((ct * cz + st * sz - 1.0) * kappa + kappa_const)
        ll[i] = acc
    if nb == 0 and not has_gps and not has_compass:
        return nb, 0.0, 0.0, STATUS_NO_TERMS
    log_total, ess = combine_normalise(prior, ll, 1.0, logw, w_out)
    if not log_total > -math.inf:
        return nb, log_total, ess, STATUS_NONFINITE
    total = 0.0
    sx = 0.0
    sy = 0.0
    ss = 0.0
    sc = 0.0
    for i in range(out_p.shape[0]):
        wi = w_out[i]
        total += wi
        sx += wi * out_p[i, 0]
        sy += wi * out_p[i, 1]
        sc += wi * cs[i, 0]
        ss += wi * cs[i, 1]
    mean[0] = sx / total
    mean[1] = sy / total
    mean[2] = math.atan2(ss, sc)
    second_moment(out_p, w_out, mean, cov)
    for j in range(3):
        if not math.isfinite(mean[j]):
            return nb, log_total, ess, STATUS_NONFINITE
        for c in range(3):
            if not math.isfinite(cov[j, c]):
                return nb, log_total, ess, STATUS_NONFINITE
    a = cov[0, 0]
    b = cov[0, 1]
    d = cov[1, 1]
    major = 0.5 * (a + d) + math.sqrt(0.25 * (a - d) * (a - d) + b * b)
    if major <= radius2 and cov[2, 2] <= heading2:
        return nb, log_total, ess, STATUS_UNIMODAL
    return nb, log_total, ess, STATUS_MULTIMODAL

"""MCL's whole control step in one compiled call: resample, inject, move, weigh, summarise.

:meth:`MonteCarloLocaliser.step <mobrob_gym.localisation.mcl.MonteCarloLocaliser.step>` runs
what :meth:`~mobrob_gym.localisation.mcl.MonteCarloLocaliser.predict`, ``update`` and
``estimate`` do as one pass of :func:`mcl_step` whenever the configuration allows (see
``step`` there): the same equations on the same random draws, in one pass, each particle's
heading sine and cosine taken once (BENCHMARKS.md, round 4, measures what that saves).

:class:`FusedStep` is that ``step`` (the localiser's base class): it checks the readings,
makes the random draws and the kernel's tables, calls :func:`mcl_step` and does the
bookkeeping after it. The random draws stay in Python, on the localiser's Generator and in
the methods' order (resampling offset, injection pool refill, injected slots, motion noise),
because numba unboxes a ``numpy.random.Generator`` argument slowly (more than the draws
cost); the kernel receives the draws.

The phases, as the three methods define them:

1. **Resample** (when ``resampling``'s ``due``): systematic pick with offset ``u0`` on the
   weights ``w`` (:func:`~mobrob_gym.localisation.mcl_kernels.systematic_gather`), then the
   injected ``poses`` (k, 3) into the ``slots`` (k,); the prior log-weights are then the
   uniform ``prior`` the caller passes.
2. **Move** (per particle, as :func:`~mobrob_gym.world.kinematics.propagate_noised`): the
   increments ``u + (rel |u| + absolute) z[i]`` through the odometry ``model``; the moved
   heading ``th`` (before wrapping) gives the one cosine and sine that everything below uses.
3. **Weigh** (per particle, as ``update``): the scan term, the likelihood-field table summed at
   the used beams' end points
   (:func:`~mobrob_gym.localisation.mcl_kernels.beam_sum`), when ``r`` has a used beam; the
   GPS term ``((x - gx)^2 + (y - gy)^2) scale + const`` when ``gps`` has 2 entries; the
   compass term ``(cos(th - z) - 1) kappa + const`` with ``cos(th - z) = cos th cos z + sin th
   sin z`` when ``compass`` is not NaN (:mod:`~mobrob_gym.localisation.measurement`); then
   ``logw``, ``w`` from ``prior + ll``
   (:func:`~mobrob_gym.localisation.mcl_kernels.combine_normalise`), unless no term was there.
4. **Summarise** (as belief.py's ``summarise`` on a unimodal belief): the weighted mean (the
   circular mean heading from the stored cosines and sines) into ``mean``, the second moment
   about it (:func:`~mobrob_gym.localisation.mcl_kernels.second_moment`) into ``cov``, and the
   unimodality test (major (x, y) variance <= ``radius2``, heading variance <= ``heading2``).

The constants come in :class:`StepTables` (built once per localiser by
:meth:`FusedStep._step_tables`), handed over as nested plain tuples and named again inside the
kernel (numba types a NamedTuple argument more slowly than a plain tuple; see
:mod:`~mobrob_gym.paths.path_kernels`).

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
from typing import Any, NamedTuple

import numpy as np

from mobrob_gym.jit import kernel
from mobrob_gym.localisation.base import Estimate, gyro_turn, increments_error
from mobrob_gym.localisation.mcl_kernels import (
    ScanTables,
    beam_sum,
    combine_normalise,
    pose_stats,
    second_moment,
    systematic_gather,
    used_beam_points,
)
from mobrob_gym.localisation.measurement import finite_compass, finite_pair
from mobrob_gym.world.kinematics import noise_std, noised_motion, propagate_noised

_PI = math.pi
_TWO_PI = 2.0 * math.pi

__all__ = ["STATUS_MULTIMODAL", "STATUS_NONFINITE", "STATUS_NO_TERMS", "STATUS_UNIMODAL",
           "FusedStep", "MotionTables", "StepTables", "frozen", "mcl_step",
           "motion_summary"]  # fmt: skip

STATUS_NO_TERMS, STATUS_UNIMODAL, STATUS_MULTIMODAL, STATUS_NONFINITE = 0, 1, 2, 3
_NO_GPS, _NO_INDEX, _NO_ROWS = np.zeros(0), np.zeros(0, np.int64), np.zeros((0, 3))


class MotionTables(NamedTuple):
    """The noised motion of :func:`~mobrob_gym.world.kinematics.propagate_noised`."""

    rel: np.ndarray  # (k,) noise std per unit of a distance increment [-] (0 on angles)
    absolute: np.ndarray  # (k,) noise std added to each increment [m or rad]
    model: int  # MOTION_DIFFERENTIAL, MOTION_TRICYCLE or MOTION_ACKERMANN
    c0: float  # the model's length: wheel base, axle distance or wheelbase [m]
    c1: float  # the tricycle's steering sign (-1 rear-steered) [-]


class StepTables(NamedTuple):
    """:func:`mcl_step`'s constants, each group a plain tuple of the NamedTuple named."""

    motion: tuple  # MotionTables
    scan: tuple  # mcl_kernels.ScanTables
    gps: tuple  # measurement.GpsTerm (scale, const)
    compass: tuple  # measurement.CompassTerm (kappa, const)
    radius2: float  # the estimate rule's unimodal bound on the (x, y) variance [m^2]
    heading2: float  # and on the heading variance [rad^2]


@kernel
def mcl_step(
    p, w, resampling, u, z, r, gps, compass, prior, out_p, logw, w_out, mean, cov, ll, tables
):  # pragma: no cover - compiled
    """One MCL control step (see the module docstring): ``p`` (N, 3) and ``w`` (N,) in;
    ``resampling`` ``(due, u0, slots, poses)``; the increments ``u`` (k,) and their noise
    draws ``z`` (N, k); the readings ``r`` (B,) (the scan model's beams), ``gps`` (2,) or
    (0,), ``compass`` [rad] or NaN; the prior log-weights ``prior`` (N,); ``out_p`` (N, 3),
    ``logw``/``w_out`` (N,), ``mean`` (3,), ``cov`` (3, 3) and ``ll`` (N,), the
    log-likelihood (kept for tempering), out; ``tables`` the :class:`StepTables`."""
    t = StepTables(*tables)
    motion = MotionTables(*t.motion)
    scan = ScanTables(*t.scan)
    gps_scale, gps_const = t.gps
    kappa, kappa_const = t.compass
    due, u0, slots, poses = resampling
    n = out_p.shape[0]
    src = p
    if due:
        scratch = np.empty((n, 3))  # the resampled set
        systematic_gather(p, w, u0, scratch)
        for j in range(slots.shape[0]):
            for c in range(3):
                scratch[slots[j], c] = poses[j, c]
        src = scratch
    cs = np.empty((n, 2))  # each particle's heading cosine and sine
    std = noise_std(u, motion.rel, motion.absolute)
    nb = used_beam_points(r, scan) if r.shape[0] > 0 else 0
    scan_x = scan.end_x[:nb]
    scan_y = scan.end_y[:nb]
    cells = np.empty(nb, dtype=np.int64)
    has_gps = gps.shape[0] == 2
    has_compass = not math.isnan(compass)
    cz = math.cos(compass) if has_compass else 0.0
    sz = math.sin(compass) if has_compass else 0.0
    for i in range(n):
        x, y, th, ct, st = noised_motion(src[i], z[i], u, std, motion.model, motion.c0, motion.c1)
        out_p[i, 0] = x
        out_p[i, 1] = y
        out_p[i, 2] = (th + _PI) % _TWO_PI - _PI
        cs[i, 0] = ct
        cs[i, 1] = st
        acc = 0.0
        if nb > 0:
            acc = beam_sum(x, y, ct, st, scan_x, scan_y, scan, cells)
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
    for i in range(n):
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
    if major <= t.radius2 and cov[2, 2] <= t.heading2:
        return nb, log_total, ess, STATUS_UNIMODAL
    return nb, log_total, ess, STATUS_MULTIMODAL


@kernel
def motion_summary(
    p, w, resampling, u, z, motion, weights, out, mean, cov, radius2, heading2
):  # pragma: no cover - compiled
    """A step without a measurement term (a step between scans): ``resample_if_due``'s
    resampling (``resampling`` as :func:`mcl_step`'s, on ``p`` (N, 3) and ``w`` (N,)), the
    motion of :func:`~mobrob_gym.world.kinematics.propagate_noised` (``u`` (k,), the draws
    ``z`` (N, k), ``motion`` a :class:`MotionTables`) into ``out`` (N, 3), then
    :func:`~mobrob_gym.localisation.mcl_kernels.pose_stats` of ``out`` with ``weights`` (N,)
    (the uniform ones after a resampling, else ``w``) into ``mean`` (3,) and ``cov`` (3, 3):
    the kernels that ``predict`` and ``estimate`` call, in one call, so the same floats.
    Returns the estimate rule's verdict on them, as ``MonteCarloLocaliser._summary_after_stats``
    writes it (the same comparisons on the same floats): :data:`STATUS_NONFINITE` when
    ``mean`` or ``cov`` has a non-finite entry, :data:`STATUS_UNIMODAL` when the major (x, y)
    variance is at most ``radius2`` [m^2] and the heading variance at most ``heading2``
    [rad^2], else :data:`STATUS_MULTIMODAL` (the caller takes the heaviest cluster)."""
    t = MotionTables(*motion)
    due, u0, slots, poses = resampling
    src = p
    if due:
        scratch = np.empty((out.shape[0], 3))  # the resampled set
        systematic_gather(p, w, u0, scratch)
        for j in range(slots.shape[0]):
            for c in range(3):
                scratch[slots[j], c] = poses[j, c]
        src = scratch
    propagate_noised(src, u, t.rel, t.absolute, z, t.model, t.c0, t.c1, out)
    pose_stats(out, weights, mean, cov)
    for j in range(3):
        if not math.isfinite(mean[j]):
            return STATUS_NONFINITE
        for c in range(3):
            if not math.isfinite(cov[j, c]):
                return STATUS_NONFINITE
    a = cov[0, 0]
    b = cov[0, 1]
    d = cov[1, 1]
    major_var = 0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b)
    if major_var <= radius2 and cov[2, 2] <= heading2:
        return STATUS_UNIMODAL
    return STATUS_MULTIMODAL


class FusedStep:
    """:meth:`step` through :func:`mcl_step`: the base class of
    :class:`~mobrob_gym.localisation.mcl.MonteCarloLocaliser`, which provides the state and
    the methods used here (``_fused`` says whether the filter allows the fused pass)."""

    _fused: bool
    _motion_only: bool
    _step_tables_kept: tuple | None = None
    _motion_tables_kept: tuple | None = None

    def step(self: Any, increments: np.ndarray, readings: Any) -> Estimate:
        """One control step: :meth:`_step`, holding resampling and injection on a step
        without a measurement term when ``resample_with_measurement`` is on (AMCL resamples
        in its laser callback: injected particles are weighted by the next scan before any
        estimate counts them)."""
        self._holding = self.config.resample_with_measurement and not self._has_terms(readings)
        try:
            return self._step(increments, readings)
        finally:
            self._holding = False

    def _step(self: Any, increments: np.ndarray, readings: Any) -> Estimate:
        """:meth:`predict`, :meth:`update`, :meth:`estimate` in one compiled pass
        (:mod:`~mobrob_gym.localisation.mcl_fused`: the same random draws in the same order,
        the same results to rounding) when the filter allows it: a stock odometry model, the
        systematic resampler, no KLD, a scan model, none of the three methods overridden by a
        subclass, and this step a scan and no beacon sighting; else the three methods. On the
        compiled path bad input raises before the belief or the generator changes (the three
        methods check the readings in ``update``, after ``predict`` moved the particles). A
        step without a measurement term (no scan, GPS, compass or beacon reading that the
        filter uses) runs :func:`motion_summary` instead whenever the filter has a stock
        model, the systematic resampler and no KLD (beam skipping or not): the three
        methods' floats, bit for bit. The returned estimate's arrays are read-only (the
        filter keeps them for :meth:`estimate`, which returns copies)."""
        if self._motion_only and not self._has_terms(readings):
            return self._motion_step(increments, readings)
        if not self._fused:
            return frozen(super().step(increments, readings))
        sm = self.config.sensors
        beacons = getattr(readings, "beacons", None) if sm.use_beacons else None
        ranges = getattr(readings, "ranges", None)
        if ranges is None or (beacons is not None and np.size(beacons)):
            return frozen(super().step(increments, readings))
        self._require()
        u = np.asarray(increments, dtype=np.float64)
        if u.shape != (self._k,) or not all(map(math.isfinite, u.tolist())):
            raise increments_error(increments, self.model, self._k)
        turn = gyro_turn(readings) if self.use_gyro else None
        if turn is not None:  # predict(increments, dtheta=turn): (forward, turn), gyro noise
            u = self.gyro_motion(u, turn)
        r = self._scan.prepared(ranges)
        gps = getattr(readings, "gps", None) if sm.use_gps else None
        gps_xy = _NO_GPS if gps is None else np.array(finite_pair(gps, "readings.gps"))
        compass = getattr(readings, "compass", None) if sm.use_compass else None
        cz = math.nan if compass is None else finite_compass(compass)
        p, rng = self._p, self.rng
        n = p.shape[0]
        resample, u0, index, rows, n_inject = self._resample_draws(n)
        z, ll = self._noise, self._loglik
        if z.shape != (n, u.shape[0]):
            z, ll = self._noise, self._loglik = np.empty((n, u.shape[0])), np.empty(n)
        rng.standard_normal(out=z)  # predict's draws, into a kept buffer
        prior = self._uniform_for(n)[0] if resample else self._logw
        out, logw, w, mean, cov = (np.empty_like(p), np.empty(n), np.empty(n), np.empty(3),
                                   np.empty((3, 3)))  # fmt: skip
        n_used, log_total, ess, status = mcl_step(
            p, self._w, (resample, u0, index, rows), u, z, r, gps_xy, cz, prior, out, logw, w,
            mean, cov, ll, self._step_tables(turn is not None),
        )  # fmt: skip
        if resample:
            self._resampled_to(out, n_inject)
        else:
            self._p, self._estimate = out, None
        if status == STATUS_NO_TERMS:  # update had nothing to weigh with
            return frozen(self.estimate())
        terms = n_used + (gps is not None) + (compass is not None)
        return self._after_fused(prior, ll, logw, w, mean, cov, log_total, ess, status, terms)

    def _resample_draws(self: Any, n: int) -> tuple:
        """``resample_if_due``'s decision and draws, for a compiled step to carry out:
        ``(resample, u0, index, rows, n_inject)`` (the systematic offset, the replaced
        particles' indexes and their injected poses; none without a resampling)."""
        self.last_injected = 0
        if self._holding:  # a step without a measurement (resample_with_measurement)
            return False, 0.0, _NO_INDEX, _NO_ROWS, 0
        n_inject = int(self.injection_probability() * n + 0.5)
        resample = not (self._ess >= self.config.resample_threshold * n and n_inject == 0)
        u0, index, rows = 0.0, _NO_INDEX, _NO_ROWS
        if resample:
            u0 = self.rng.random()
            if n_inject > 0:
                n_inject = min(n_inject, n)
                index, rows = self._injection(n, n_inject)
        return resample, u0, index, rows, n_inject

    def _resampled_to(self: Any, particles: np.ndarray, n_inject: int) -> None:
        """Keep the compiled step's resampled ``particles`` and count the resampling."""
        self._set(particles)
        self.n_resamples += 1
        if n_inject > 0:
            self.last_injected = n_inject
            self.total_injected += n_inject

    def _has_terms(self: Any, readings: Any) -> bool:
        """Whether ``update(readings)`` would weigh with anything (``joint_loglik``'s terms:
        a scan, GPS, a compass reading, beacon sightings, each where the filter uses it);
        a scan of max-range beams only counts here, though it weighs with nothing."""
        sm = self.config.sensors
        if self._scan is not None and getattr(readings, "ranges", None) is not None:
            return True
        if sm.use_gps and getattr(readings, "gps", None) is not None:
            return True
        if sm.use_compass and getattr(readings, "compass", None) is not None:
            return True
        if sm.use_beacons:
            beacons = getattr(readings, "beacons", None)
            return beacons is not None and bool(np.size(beacons))
        return False

    def _motion_step(self: Any, increments: np.ndarray, readings: Any) -> Estimate:
        """``predict``, ``update`` (which has nothing to weigh with) and ``estimate`` of a
        step without a measurement term, through :func:`motion_summary`: the same checks,
        draws (in ``resample_if_due``'s and ``predict``'s order), state and floats as the
        three methods."""
        turn = gyro_turn(readings) if self.use_gyro else None
        self._require()
        u = np.asarray(increments, dtype=np.float64)
        if u.shape != (self._k,) or not all(map(math.isfinite, u.tolist())):
            raise increments_error(increments, self.model, self._k)
        if turn is not None:
            u = self.gyro_motion(u, turn)
        elif not u.flags.c_contiguous:
            u = np.ascontiguousarray(u)
        p, rng = self._p, self.rng
        n = p.shape[0]
        resample, u0, index, rows, n_inject = self._resample_draws(n)
        z = self._motion_noise
        if z.shape != (n, u.shape[0]):
            z = self._motion_noise = np.empty((n, u.shape[0]))
        rng.standard_normal(out=z)  # predict's draws
        weights = self._uniform_for(n)[1] if resample else self._w
        out, mean, cov = np.empty_like(p), np.empty(3), np.empty((3, 3))
        cfg = self.config
        status = motion_summary(p, self._w, (resample, u0, index, rows), u, z,
                                self._motion_tables(turn is not None), weights, out, mean, cov,
                                cfg.cluster_radius**2, cfg.cluster_heading**2)  # fmt: skip
        if resample:
            self._resampled_to(out, n_inject)
        else:
            self._p = out
        if status == STATUS_UNIMODAL:  # finite: valid unless degenerate (_estimate_of)
            est = Estimate(mean, cov, self._ess / n, not self._degenerate)
        else:
            if status == STATUS_MULTIMODAL:
                mean, cov = self._cluster_summary(out, weights, mean, cov)
            est = self._estimate_of(mean, cov)
        est.pose.flags.writeable = est.cov.flags.writeable = False
        self._estimate = est
        return est

    def _motion_tables(self: Any, gyro: bool) -> tuple:
        """The :class:`MotionTables` of the encoders' or (``gyro``) the gyro-aided motion, as
        plain tuples (built once)."""
        if self._motion_tables_kept is None:
            self._motion_tables_kept = (
                tuple(MotionTables(self._std_rel, self._std_abs, *self._motion)),
                tuple(MotionTables(self._gyro_std_rel, self._gyro_std_abs, *self._gyro_motion)),
            )
        return self._motion_tables_kept[1 if gyro else 0]

    def _step_tables(self: Any, gyro: bool = False) -> tuple:
        """:class:`StepTables` of this filter as nested plain tuples (built once each): the
        encoders' motion, or (``gyro``) the gyro-aided ``(forward, dtheta)`` motion."""
        if self._step_tables_kept is None:
            cfg, terms = self.config, self._terms
            kept = []
            for motion in (MotionTables(self._std_rel, self._std_abs, *self._motion),
                           MotionTables(self._gyro_std_rel, self._gyro_std_abs,
                                        *self._gyro_motion)):  # fmt: skip
                tables = StepTables(
                    tuple(motion), tuple(self._scan.tables), tuple(terms.gps),
                    tuple(terms.compass), cfg.cluster_radius**2, cfg.cluster_heading**2,
                )  # fmt: skip
                kept.append(tuple(tables))
            self._step_tables_kept = tuple(kept)
        return self._step_tables_kept[1 if gyro else 0]

    def _after_fused(
        self: Any, prior, ll, logw, w, mean, cov, log_total, ess, status, terms
    ) -> Estimate:
        """``update``'s and ``estimate``'s bookkeeping after a fused step with a measurement
        term: normalised weights (or a degenerate uniform belief), tempering, the likelihood
        averages, the estimate (the kernel's when unimodal and untempered, else the rule's)."""
        self.last_temper = 1.0
        if not math.isfinite(log_total):  # as _normalise: uniform and degenerate
            self._set(self._p)
            self._degenerate = True
            return frozen(self.estimate())
        n = self._p.shape[0]
        self._logw, self._w, self._ess, self._degenerate = logw, w, float(ess), False
        log_avg: float | None = float(log_total)
        floor = self.config.min_ess_fraction * n
        if self._ess < floor and floor > 1.0:
            self.last_temper = beta = self._temper(prior, ll, floor)
            log_avg = self._normalise(prior, ll, beta)
            status = -1  # the kernel's summary is of other weights
        if log_avg is not None:
            self._track_likelihood(log_avg / terms)
        if status != STATUS_UNIMODAL:
            return frozen(self.estimate())
        mean.flags.writeable = cov.flags.writeable = False
        self._estimate = est = Estimate(mean, cov, self._ess / n, True)
        return est


def frozen(est: Estimate) -> Estimate:
    """``est`` with read-only arrays (what :meth:`FusedStep.step` returns)."""
    est.pose.flags.writeable = est.cov.flags.writeable = False
    return est

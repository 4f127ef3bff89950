"""Monte Carlo localisation (particle filter), like ROS Nav2 AMCL; vectorised over (N, 3) arrays.

The particle filter's three phases (``docs/theory.md``, MCL with resampling), in this order per
control step::

    predict(u):   [resample if due, with augmented-MCL injection / KLD count]  ->  motion
    update(z):    weights *= p(z | particle)      (log domain, normalised with logsumexp)
    estimate():   summary of the weighted set     (belief.py rule; mcl_estimate.py)

Resampling is deferred to the start of the next :meth:`predict`, so :meth:`estimate` always
summarises the weighted posterior and freshly injected random particles are weighted by a
measurement before any estimate sees them.

- **Motion** (noise on the inputs): each particle moves by
  ``model.propagate`` with its own noised increments; a distance-kind increment ``d`` [m] gets
  std ``a_rel |d| + a_abs``, an angle-kind increment std ``a_angle`` [rad]. The stock odometry
  models (``model.compiled_motion()``) do both in one compiled pass
  (:func:`~mobrob_gym.world.kinematics.propagate_noised`, the same arithmetic).
- **Gyro** (``use_gyro``): a step with a gyro reading moves each particle by the encoders'
  forward travel and the gyro's turn ``readings.gyro * readings.dt``, noised with std
  ``a_rel |forward| + a_abs`` and ``gyro_abs + gyro_rel |dtheta|``
  (:class:`~mobrob_gym.localisation.gyro_odometry.GyroOdometry`, compiled).
- **Measurement**: the range scan through the likelihood field (``likelihood_field.py``,
  ``scan_model.py``: robust ``z_hit`` Gaussian + ``z_rand`` mixture per beam, max-range beams
  skipped; with ``scan.beam_skip`` also the beams most particles disagree with, AMCL's
  ``do_beamskip``, in numpy: the step is then not fused); GPS as an isotropic Gaussian on
  position (``gps_std``); compass as a von Mises density on the wrapped heading error
  (concentration ``1 / compass_std^2``, normalised by its Gaussian approximation); beacon
  sightings ``[landmark index, range, bearing]`` as Gaussians on range and wrapped bearing
  (``measurement.py``; an anonymous one, index -1, by its best landmark per particle).
  Missing readings (None) are skipped; their sum per particle: ``mcl_weighting.py``.
- **Tempering** (a guard against particle depletion, strongest in global mode where a peaked
  16-beam likelihood would otherwise put all weight on one lucky particle, often on a
  look-alike pose): if one update would drop ESS / N below ``min_ess_fraction``, its
  log-likelihood is multiplied by the largest ``beta <= 1`` (bisection) that keeps ESS / N at
  that floor (``last_temper`` records it; ``mcl_weighting.temper``). Tracking with a good
  belief rarely triggers it.
- **Resampling** with the configured resampler (``resampling.py``, systematic by default) when
  ``ESS / N < resample_threshold``, or when augmented MCL wants to inject particles.
- **Augmented MCL** (Thrun et al., *Probabilistic Robotics*, table 8.3): ``w_slow``, ``w_fast``
  are exponential averages (rates ``alpha_slow << alpha_fast``) of the measurement likelihood
  per measurement term (the geometric mean over beams and readings of the weighted mean
  likelihood, so the number of beams does not set the scale); at resampling
  ``round(max(0, 1 - w_fast / w_slow) * N)`` particles (picked uniformly, without
  replacement) are replaced by poses drawn uniformly over ``map.free_space_sample`` with a
  uniform heading; both averages carry on, as in Thrun's table (Nav2 AMCL restarts them after
  an injection, which injects less often). The poses come from a pool of ``injection_pool``
  (64) drawn at once (i.i.d.: the same distribution), refilled when it runs short; with
  ``slot_pool`` > 0 (v1) the replaced slots come by Floyd's algorithm (compiled) from a pool
  of that many uniforms, else from ``resampling.distinct_indexes`` per injection
  (``injection.py``).
- **Local re-spread after a global start** (``global_respread`` > 0): that share of each
  injection is drawn about the weighted belief (a particle picked by weight plus noise of std
  ``respread_xy``, ``respread_heading``) instead of over the map, from a global
  :meth:`~MonteCarloLocaliser.reset` to the next reset (``injection.py``; ``docs/theory.md``
  5.10): the cloud that wins a global start has collapsed onto particles 0.1-0.25 m off the
  truth, and these give the scan something nearer to choose. Tracking starts do it only with
  ``loss_respread`` > 0, from the first resampling that injects at least that share of the
  particles (the filter counts itself lost, as after a kidnapping) to the next reset.
- **KLD-sampling** (``kld.py``) when ``kld`` is on: the count adapts in ``[n_min, n_max]`` at
  each resampling.
- **Global mode**: particles uniform over the map's free space (``n_max`` of them with KLD on,
  else ``n_global``, or ``n_particles`` when that is 0); **tracking**: Gaussian about the given
  pose with std ``spread``. Both start the likelihood averages afresh: ``w_fast`` and
  ``w_slow`` from the first measurement's average, except that with
  ``global_fit_fraction`` > 0 a global start seeds ``w_slow`` with
  ``scan_model.explained_fit`` (the fit of a scan of which that fraction of beams ends on a
  wall): the first average over particles spread over the map is far below what a localised
  filter scores, and a belief converged on a wrong pose would then never look bad enough to
  inject (``docs/theory.md`` 5.9).
- **Beam skipping only once converged** (AMCL's rule): with ``scan.beam_skip``, each update
  first tests the particles (``scan_model.converged``: ``beam_skip_converged_fraction`` of
  them within ``beam_skip_converged_distance`` of their median along each axis); while they
  are spread, every beam counts.

:meth:`MonteCarloLocaliser.step` runs the three phases as one compiled pass where the filter
allows it (``mcl_fused.py``: the same draws, the same results to rounding). A step without a
measurement term (between two scans of a scanner with a ``scan_rate``) is one compiled call
(``mcl_fused.motion_summary``) with the very floats of the three methods, beam skipping or
not; the estimate's rule (``belief.summarise``) and beam skipping's per-beam pass are compiled
with the same floats too (``mcl_kernels.cluster_summary``, ``beam_skip_table``).

All randomness comes from the Generator given at construction: same seed, same results.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobrob_gym.angles import wrap_angle
from mobrob_gym.localisation.base import (
    Estimate,
    Localiser,
    check_mode,
    check_pose,
    check_spread,
    increments_error,
    kind_masks,
)
from mobrob_gym.localisation.config import MclConfig
from mobrob_gym.localisation.free_space import (
    FreeSpaceSampler,
    cached_sampler,
    supports_fast_sampling,
)
from mobrob_gym.localisation.gyro_odometry import GyroOdometry, encoder_forward, encoder_motion
from mobrob_gym.localisation.injection import Injection
from mobrob_gym.localisation.kld import kld_resample, upper_quantile
from mobrob_gym.localisation.likelihood_field import LikelihoodField, cached_field
from mobrob_gym.localisation.mcl_estimate import ParticleSummary
from mobrob_gym.localisation.mcl_fused import FusedStep
from mobrob_gym.localisation.mcl_kernels import (
    combine_normalise,
    systematic_gather,
)
from mobrob_gym.localisation.mcl_weighting import joint_loglik, log_ema, temper
from mobrob_gym.localisation.measurement import measurement_terms
from mobrob_gym.localisation.resampling import get_resampler
from mobrob_gym.localisation.scan_model import ScanLikelihood, converged, explained_fit
from mobrob_gym.world.kinematics import propagate_noised

__all__ = ["MonteCarloLocaliser"]


def _read_only(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v


class MonteCarloLocaliser(FusedStep, Injection, ParticleSummary, Localiser):
    """Particle-filter localiser (see the module docstring).

    ``map`` needs ``walls``, ``bounds``, ``landmarks`` and ``free_space_sample(rng, n,
    clearance)`` (global mode and injection); ``scanner`` (optional) needs ``beam_angles`` and
    ``config.max_range``. Exposes ``particles`` (N, 3), ``weights`` (N,), ``ess``,
    ``n_particles``, ``field`` (the likelihood field or None) and counters ``n_resamples``,
    ``last_injected``, ``total_injected``.

    ``field``: a prebuilt :class:`LikelihoodField` of this ``map`` to reuse (building one costs
    milliseconds; the env caches them per map); it must match ``config.scan`` and the scanner's
    ``max_range``, else ``ValueError`` (``likelihood_field.likelihood_field_for`` builds the
    matching one). ``cache``: a dict the caller keeps across localisers of the same map (the
    env keeps one per named track) where the field and the free-space sampler
    (:class:`~mobrob_gym.localisation.free_space.FreeSpaceSampler`: ``map.free_space_sample``'s
    points, faster) are looked up by content keys and stored when built.
    """

    name = "mcl"

    def __init__(
        self,
        odometry_model: Any,
        map: Any,
        scanner: Any = None,
        config: MclConfig | None = None,
        rng: np.random.Generator | None = None,
        field: LikelihoodField | None = None,
        cache: dict[Any, Any] | None = None,
        *,
        use_gyro: bool = False,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError("mcl needs a numpy.random.Generator (rng=np.random.default_rng(seed))")
        cfg = config or MclConfig()
        self.config = cfg
        self.model = odometry_model
        self.map = map
        self.rng = rng
        dist, _ = kind_masks(odometry_model)
        n = cfg.motion_noise
        self._k = dist.size
        self._std_rel = np.where(dist, n.a_rel, 0.0)
        self._std_abs = np.where(dist, n.a_abs, n.a_angle)
        compiled = getattr(odometry_model, "compiled_motion", None)
        self._motion = compiled() if compiled is not None else None  # propagate_noised args
        self.use_gyro = bool(use_gyro)  # step() turns by the gyro (gyro_odometry.py)
        self._gyro_std_rel = np.array([n.a_rel, n.gyro_rel])
        self._gyro_std_abs = np.array([n.a_abs, n.gyro_abs])
        self._gyro_motion = GyroOdometry().compiled_motion()
        self._resampler = get_resampler(cfg.resampler)
        self._z = upper_quantile(cfg.kld_delta)
        self.field: LikelihoodField | None = None
        self._scan: ScanLikelihood | None = None
        if scanner is not None and cfg.use_scan:
            if map is None:
                raise ValueError("mcl with a range scanner needs a map (walls and bounds)")
            max_range = float(scanner.config.max_range)
            self.field = cached_field(map, max_range, cfg, field, cache)
            cap = max(cfg.n_particles, cfg.n_global, cfg.n_max if cfg.kld else 0)
            sc = cfg.scan
            skip = (sc.beam_skip_distance, sc.beam_skip_threshold, sc.beam_skip_error_threshold)
            self._scan = ScanLikelihood(
                self.field, scanner.beam_angles, max_range, sc.max_beams, capacity=cap,
                beam_skip=skip if sc.beam_skip else None,
            )  # fmt: skip
        # w_slow's seed at a global start (config.global_fit_fraction; None: the first scan's)
        self._global_fit: float | None = None
        if self._scan is not None and cfg.global_fit_fraction > 0.0:
            sc = cfg.scan
            self._global_fit = explained_fit(cfg.global_fit_fraction, sc.z_hit, sc.z_rand,
                                             sc.sigma_hit, max_range, sc.beam_exponent)  # fmt: skip
        lm = None if map is None else getattr(map, "landmarks", None)
        self._landmarks = np.zeros((0, 2)) if lm is None else np.asarray(lm, float).reshape(-1, 2)
        self._sampler: FreeSpaceSampler | None = None
        if map is not None and supports_fast_sampling(map):
            self._sampler = cached_sampler(map, cfg.free_space_clearance, cache)
        self._fast_resample = cfg.resampler == "systematic"
        self._k_range = range(self._k)
        self._p: np.ndarray | None = None
        self._logw = np.zeros(0)
        self._w = np.zeros(0)
        self._ess = 0.0
        self._log_slow: float | None = None
        self._log_fast: float | None = None
        self._estimate: Estimate | None = None
        self._degenerate = False
        self.n_resamples = 0
        self._holding = False  # step() holds resampling on a step without a measurement
        self.last_injected = 0
        self.total_injected = 0
        self.last_temper = 1.0
        self._pool, self._pool_next = np.zeros((0, 3)), 0  # injection poses, next unused
        self._slot_u, self._slot_next = np.zeros(0), 0  # slot_pool's uniforms, next unused
        self._uniform = (np.zeros(0), np.zeros(0))  # uniform log-weights and weights
        self._map_bounds = None if map is None else tuple(float(b) for b in map.bounds)
        self._terms = measurement_terms(cfg.sensors)  # the GPS, compass, beacon constants
        self._noise = np.empty((0, self._k))  # step()'s motion noise draws
        self._loglik = np.empty(0)  # step()'s log-likelihood (kept for tempering)
        own = all(getattr(type(self), m) is getattr(MonteCarloLocaliser, m)
                  for m in ("predict", "update", "estimate", "resample_if_due"))  # fmt: skip
        # step() without a measurement term as one compiled pass (mcl_fused.FusedStep)
        self._motion_only = self._motion is not None and self._fast_resample and not cfg.kld and own
        self._motion_noise = np.empty((0, self._k))  # its motion noise draws
        self._fused = (  # step() in one compiled pass (mcl_fused.FusedStep)
            self._motion is not None and self._fast_resample and not cfg.kld
            and self._scan is not None and own and not cfg.scan.beam_skip
        )  # fmt: skip

    # -- state ------------------------------------------------------------------------------
    @property
    def particles(self) -> np.ndarray:
        """(N, 3) particle poses [m, m, rad] (read-only view)."""
        self._require()
        return _read_only(self._p)

    @property
    def weights(self) -> np.ndarray:
        """(N,) normalised weights (read-only view)."""
        self._require()
        return _read_only(self._w)

    @property
    def ess(self) -> float:
        """Effective sample size ``1 / sum(w^2)`` [-]."""
        return self._ess

    @property
    def n_particles(self) -> int:
        return 0 if self._p is None else int(self._p.shape[0])

    def _require(self) -> None:
        if self._p is None:
            raise RuntimeError("mcl: call reset() before predict/update/particles")

    def _uniform_for(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Uniform log-weights and weights (n,): shared, read-only (never written in place)."""
        if self._uniform[0].shape[0] != n:
            self._uniform = (_read_only(np.full(n, -math.log(n))), _read_only(np.full(n, 1.0 / n)))
        return self._uniform

    def _set(self, particles: np.ndarray) -> None:
        n = particles.shape[0]
        self._p = particles
        self._logw, self._w = self._uniform_for(n)
        self._ess = float(n)
        self._estimate = None
        self._degenerate = False

    def load_belief(self, particles: np.ndarray, weights: np.ndarray | None = None) -> None:
        """Replace the belief by ``particles`` (N, 3) with optional ``weights`` (N,)."""
        p = np.array(particles, dtype=np.float64).reshape(-1, 3)
        if p.shape[0] == 0:
            raise ValueError("load_belief needs at least one particle")
        self._set(p)
        if weights is not None:
            w = np.asarray(weights, dtype=np.float64)
            if w.shape != (p.shape[0],) or np.any(w < 0) or not w.sum() > 0:
                raise ValueError("weights must be (N,) non-negative with a positive sum")
            with np.errstate(divide="ignore"):
                self._normalise(np.log(w))

    def reset(
        self,
        pose: np.ndarray | None = None,
        spread: np.ndarray | None = None,
        mode: str = "tracking",
    ) -> None:
        cfg = self.config
        self._log_slow = self._log_fast = None
        if check_mode(mode) == "global":
            self._set(self._uniform_free(cfg.n_max if cfg.kld else cfg.n_global or cfg.n_particles))
            self._log_slow = self._global_fit  # None: seeded by the first scan, as in tracking
            self._respreading = cfg.global_respread > 0.0  # injection.py: about the belief too
        else:
            self._respreading = False
            if pose is None:
                raise ValueError("mcl: tracking mode needs a start pose (3,); or use mode='global'")
            p0, s = check_pose(pose), check_spread(spread)
            p = p0 + self.rng.standard_normal((cfg.n_particles, 3)) * s
            p[:, 2] = wrap_angle(p[:, 2])
            self._set(p)
        self.n_resamples = self.last_injected = self.total_injected = 0
        self._pool, self._pool_next = np.zeros((0, 3)), 0
        self._slot_u, self._slot_next = np.zeros(0), 0

    # -- motion -----------------------------------------------------------------------------
    def predict(self, increments: np.ndarray, dtheta: float | None = None) -> None:
        """Resample if due (see :meth:`resample_if_due`), then move every particle (noised);
        with the gyro's turn ``dtheta`` [rad] by ``(forward, dtheta)`` (gyro_odometry.py)."""
        self._require()
        u = np.asarray(increments, dtype=np.float64)
        if u.shape != (self._k,) or not all(map(math.isfinite, u.tolist())):
            raise increments_error(increments, self.model, self._k)
        if dtheta is not None:
            v = self.gyro_motion(u, dtheta)
            self.resample_if_due()
            z = self.rng.standard_normal((self._p.shape[0], 2))
            out = np.empty_like(self._p)
            propagate_noised(self._p, v, self._gyro_std_rel, self._gyro_std_abs, z,
                             *self._gyro_motion, out)  # fmt: skip
            self._p = out
            self._estimate = None
            return
        self.resample_if_due()
        z = self.rng.standard_normal((self._p.shape[0], self._k))
        if self._motion is not None:  # the stock models: noise and motion in one compiled pass
            out = np.empty_like(self._p)
            propagate_noised(self._p, u, self._std_rel, self._std_abs, z, *self._motion, out)
            self._p = out
        else:
            z *= np.abs(u) * self._std_rel + self._std_abs
            z += u
            self._p = np.asarray(self.model.propagate(self._p, z), dtype=np.float64)
        self._estimate = None

    def gyro_motion(self, increments: np.ndarray, dtheta: float) -> np.ndarray:
        """``(forward [m], dtheta [rad])`` (2,): the encoders' forward travel of
        ``increments`` and the gyro's turn (checked finite)."""
        dtheta = float(dtheta)
        if not math.isfinite(dtheta):
            raise ValueError(f"dtheta must be finite [rad], got {dtheta}")
        u = increments
        if (self._motion is not None and type(u) is np.ndarray and u.dtype == np.float64
                and u.shape == (self._k,) and u.flags.c_contiguous):  # fmt: skip
            return np.array([encoder_forward(u, *self._motion), dtheta])  # the same float
        return np.array([encoder_motion(self.model, increments)[0], dtheta])

    # -- resampling -------------------------------------------------------------------------
    def injection_probability(self) -> float:
        """Augmented MCL's ``max(0, 1 - w_fast / w_slow)`` (0 when off or not yet averaged)."""
        if not self.config.augmented or self._log_slow is None or self._log_fast is None:
            return 0.0
        return max(0.0, 1.0 - math.exp(min(0.0, self._log_fast - self._log_slow)))

    def resample_if_due(self) -> bool:
        """Resample when ``ESS / N < resample_threshold`` or particles are to be injected."""
        self._require()
        cfg = self.config
        n = self._p.shape[0]
        self.last_injected = 0
        if self._holding:  # step() without a measurement (resample_with_measurement)
            return False
        n_inject = int(self.injection_probability() * n + 0.5)
        if self._ess >= cfg.resample_threshold * n and n_inject == 0:
            return False
        if cfg.kld:
            new = self._p[
                kld_resample(
                    self._p,
                    self._w,
                    self.rng,
                    self._resampler,
                    n_min=cfg.n_min,
                    n_max=cfg.n_max,
                    epsilon=cfg.kld_epsilon,
                    z=self._z,
                    bin_xy=cfg.kld_bin_xy,
                    bin_theta=cfg.kld_bin_theta,
                )
            ]
        elif self._fast_resample:  # systematic on the filter's own normalised weights
            new = np.empty_like(self._p)
            systematic_gather(self._p, self._w, self.rng.random(), new)
        else:
            new = self._p[self._resampler(self._w, self.rng)]
        if n_inject > 0:
            n_inject = min(n_inject, new.shape[0])
            if cfg.loss_respread > 0.0 and n_inject >= cfg.loss_respread * n:
                self._respreading = True  # lost while tracking: re-spread as after a global start
            slots, rows = self._injection(new.shape[0], n_inject)
            new[slots] = rows
            self.last_injected = n_inject
            self.total_injected += n_inject
        self._set(new)
        self.n_resamples += 1
        return True

    # -- measurement ------------------------------------------------------------------------
    def update(self, readings: Any) -> None:
        """Weight the particles by the likelihood of ``readings`` (see the module docstring)."""
        self._require()
        if self._scan is not None and self._scan.beam_skip is not None:  # AMCL: once converged
            sc = self.config.scan
            self._scan.skipping = converged(
                self._p, sc.beam_skip_converged_distance, sc.beam_skip_converged_fraction
            )
        ll, terms = joint_loglik(
            self._p, readings, self._scan, self.config.sensors, self._terms, self._landmarks
        )
        if ll is None:
            return
        ll = np.ascontiguousarray(ll, dtype=np.float64)
        prior = self._logw
        log_avg = self._normalise(prior, ll)
        self.last_temper = 1.0
        floor = self.config.min_ess_fraction * self._p.shape[0]
        if log_avg is not None and self._ess < floor and floor > 1.0:
            self.last_temper = beta = self._temper(prior, ll, floor)
            log_avg = self._normalise(prior, ll, beta)
        if log_avg is not None and terms:
            self._track_likelihood(log_avg / terms)

    _temper = staticmethod(temper)  # also the fused step's

    def _normalise(
        self, prior: np.ndarray, ll: np.ndarray | None = None, beta: float = 1.0
    ) -> float | None:
        """Store ``prior + beta * ll`` normalised as the log-weights (compiled:
        :func:`~mobrob_gym.localisation.mcl_kernels.combine_normalise`); return the log of
        the weighted mean likelihood, or None (and a uniform, degenerate belief) when no
        particle has a finite log-weight."""
        n = prior.shape[0]
        if ll is None:
            ll = np.zeros(n)
        logw, w = np.empty(n), np.empty(n)
        log_total, ess = combine_normalise(prior, ll, float(beta), logw, w)
        if not math.isfinite(log_total):  # cannot happen with the z_rand floor; stay usable
            self._set(self._p)
            self._degenerate = True
            return None
        self._logw, self._w = logw, w
        self._ess = float(ess)
        self._estimate = None
        self._degenerate = False
        return float(log_total)

    def _track_likelihood(self, log_avg: float) -> None:
        cfg = self.config
        if not cfg.augmented:
            return
        if self._log_fast is None:  # the first average (w_slow may hold a global seed)
            self._log_fast = log_avg
            if self._log_slow is None:
                self._log_slow = log_avg
            return
        self._log_slow = log_ema(self._log_slow, log_avg, cfg.alpha_slow)
        self._log_fast = log_ema(self._log_fast, log_avg, cfg.alpha_fast)

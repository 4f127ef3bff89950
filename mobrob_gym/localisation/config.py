"""Typed configuration of the localisers: one frozen dataclass per localiser, bundled.

``LocaliserConfig(name="mcl", oracle=..., odometry=..., ekf=..., mcl=...)``: ``name`` picks the
localiser that :func:`mobrob_gym.localisation.make_localiser` builds by default; each
sub-config holds that localiser's parameters. Build from YAML-like mappings with
``mobrob_gym.config.from_mapping(LocaliserConfig, {...})``.

The shared pieces:

- :class:`MotionNoiseConfig`: the seed's "trivial" motion model, noise on the odometry inputs.
  A distance-kind increment ``d`` [m] gets a standard deviation ``a_rel * |d| + a_abs``, an
  angle-kind increment a standard deviation ``a_angle`` [rad] (per prediction step). With
  ``LocaliserConfig.use_gyro`` the localisers predict on ``(forward, dtheta)`` (gyro-aided
  odometry, ``gyro_odometry.py``): the forward travel with ``a_rel |d| + a_abs``, the gyro's
  turn with ``gyro_abs + gyro_rel |dtheta|``.
- :class:`LateralNoiseConfig`: the Gaussian localisers' sideways motion noise (slip across the
  heading, the odometry equations' error in turns), zero by default.
- :class:`SensorModelConfig`: what the filter believes about the absolute sensors' noise
  (it may differ from the simulated noise on purpose).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mobrob_gym.config import (
    check_choice,
    check_in_range,
    check_int,
    check_nonneg,
    check_positive,
)

__all__ = [
    "LOCALISER_NAMES",
    "EkfConfig",
    "LateralNoiseConfig",
    "LikelihoodFieldConfig",
    "LocaliserConfig",
    "MclConfig",
    "MotionNoiseConfig",
    "OdometryConfig",
    "OracleConfig",
    "SensorModelConfig",
]

LOCALISER_NAMES = ("oracle", "odometry", "ekf", "mcl")


@dataclass(frozen=True)
class MotionNoiseConfig:
    """Noise on the odometry increments (per prediction step)."""

    a_rel: float = 0.1  # [-] distance std per metre of that increment
    a_abs: float = 0.005  # [m] distance std added per step (keeps a stopped robot honest)
    a_angle: float = 0.01  # [rad] std of each angle-kind increment
    # with LocaliserConfig.use_gyro the turn of a step is the gyro's: its std is
    # gyro_abs + gyro_rel |dtheta| (the forward travel keeps a_rel |d| + a_abs)
    gyro_abs: float = 0.001  # [rad] turn std per step (the integrated rate noise and bias)
    gyro_rel: float = 0.05  # [-] turn std per radian turned (the gyro's scale-factor error)

    def __post_init__(self) -> None:
        check_nonneg("a_rel", self.a_rel)
        check_nonneg("a_abs", self.a_abs, "m")
        check_nonneg("a_angle", self.a_angle, "rad")
        check_nonneg("gyro_abs", self.gyro_abs, "rad")
        check_nonneg("gyro_rel", self.gyro_rel)


@dataclass(frozen=True)
class SensorModelConfig:
    """The filter's model of the absolute sensors; ``use_*`` switch a source off."""

    gps_std: float = 0.5  # [m] per axis
    compass_std: float = 0.05  # [rad]
    beacon_range_std: float = 0.1  # [m]
    beacon_bearing_std: float = 0.05  # [rad]
    use_gps: bool = True
    use_compass: bool = True
    use_beacons: bool = True

    def __post_init__(self) -> None:
        check_positive("gps_std", self.gps_std, "m")
        check_positive("compass_std", self.compass_std, "rad")
        check_positive("beacon_range_std", self.beacon_range_std, "m")
        check_positive("beacon_bearing_std", self.beacon_bearing_std, "rad")


@dataclass(frozen=True)
class OracleConfig:
    """The oracle has no parameters: it reports the true pose (ablation only)."""


@dataclass(frozen=True)
class LateralNoiseConfig:
    """Sideways motion noise of the Gaussian predict (dead reckoning, EKF): the robot's
    displacement across its new heading, which no odometry increment can express.

    Per prediction step the pose moves sideways (along ``(-sin, cos)(theta')``) by a zero-mean
    Gaussian of std ``a_rel |forward| + a_turn |forward dtheta| + a_abs``, with ``forward`` [m] and
    ``dtheta`` [rad] the step's travel and turn (the gyro's turn with ``use_gyro``). What it
    covers: sideways slip of the wheels (``a_rel``: low-friction patches, thresholds), and the
    odometry equations' own error in turns (``a_turn``: the seed's update moves along the *new*
    heading, where an arc's chord lies half a turn back, ``forward dtheta / 2`` sideways, plus
    the skid of the tyres in a curve). All zero (the default): the predict is the v0 one, bit
    for bit. ``docs/localisation_results.md`` has the measured values.
    """

    a_rel: float = 0.0  # [-] sideways std per metre travelled
    a_turn: float = 0.0  # [1/rad] sideways std per metre travelled and radian turned
    a_abs: float = 0.0  # [m] sideways std per step

    def __post_init__(self) -> None:
        check_nonneg("lateral.a_rel", self.a_rel)
        check_nonneg("lateral.a_turn", self.a_turn, "1/rad")
        check_nonneg("lateral.a_abs", self.a_abs, "m")

    @property
    def active(self) -> bool:
        """Whether any term is non-zero (else the predict skips the sideways term)."""
        return self.a_rel > 0.0 or self.a_turn > 0.0 or self.a_abs > 0.0


@dataclass(frozen=True)
class OdometryConfig:
    """Dead reckoning: covariance grown with the linearised motion-noise model."""

    motion_noise: MotionNoiseConfig = field(default_factory=MotionNoiseConfig)
    lateral: LateralNoiseConfig = field(default_factory=LateralNoiseConfig)


@dataclass(frozen=True)
class EkfConfig:
    """Extended Kalman filter on the vehicle's odometry model."""

    motion_noise: MotionNoiseConfig = field(default_factory=MotionNoiseConfig)
    lateral: LateralNoiseConfig = field(default_factory=LateralNoiseConfig)
    sensors: SensorModelConfig = field(default_factory=SensorModelConfig)
    jacobian: str = "analytic"  # "analytic" (pose part closed form) | "numeric" (both by FD)
    fd_step: float = 1e-6  # [m or rad] central finite-difference step
    gate_chi2: float = 0.0  # [-] reject a measurement whose Mahalanobis^2 exceeds this; 0: off
    # anonymous beacon sightings: nearest landmark in Mahalanobis distance, accepted within
    # this chi-square gate; 9.21 is the 99 % quantile of chi-square with 2 dof (range, bearing)
    association_gate: float = 9.21  # [-]

    def __post_init__(self) -> None:
        check_choice("jacobian", self.jacobian, ("analytic", "numeric"))
        check_positive("fd_step", self.fd_step, "m or rad")
        check_nonneg("gate_chi2", self.gate_chi2)
        check_positive("association_gate", self.association_gate)


@dataclass(frozen=True)
class LikelihoodFieldConfig:
    """Range-scan model of MCL: the likelihood field (see ``likelihood_field.py``)."""

    resolution: float = 0.05  # [m] grid cell side
    sigma_hit: float = 0.2  # [m] std of a beam end point about the nearest wall
    z_hit: float = 0.9  # [-] weight of the Gaussian ("hit") part of the mixture
    z_rand: float = 0.1  # [-] weight of the uniform part (density z_rand / max_range)
    beam_exponent: float = 1.0  # [-] scales each beam's log-likelihood (< 1: tempered)
    max_beams: int = 0  # [-] use at most this many evenly spaced beams; 0: all
    # beam skipping (ROS AMCL do_beamskip): leave out the beams most particles disagree with
    # (unmapped objects); defaults of the Nav2 AMCL configuration guide (docs.nav2.org,
    # "Configuring AMCL": beam_skip_distance 0.5, beam_skip_threshold 0.3,
    # beam_skip_error_threshold 0.9, do_beamskip false)
    beam_skip: bool = False
    beam_skip_distance: float = 0.5  # [m] an end point this near a wall agrees with the map
    beam_skip_threshold: float = 0.3  # [-] agreeing particle fraction below which a beam goes
    beam_skip_error_threshold: float = 0.9  # [-] skipped-beam fraction that forces all beams
    # AMCL skips beams only once the filter has converged (amcl_laser.cpp: "we only do beam
    # skipping if the filter has converged"; pf.c pf_update_converged: every particle within
    # dist_threshold 0.5 m of the mean along each axis). Converged here: at least
    # beam_skip_converged_fraction of the particles within that distance of their median (1:
    # AMCL's every particle; below 1 leaves room for augmented MCL's injected ones)
    beam_skip_converged_distance: float = 0.5  # [m]; 0: skip beams whatever the belief
    beam_skip_converged_fraction: float = 1.0  # [-]

    def __post_init__(self) -> None:
        check_positive("resolution", self.resolution, "m")
        check_positive("sigma_hit", self.sigma_hit, "m")
        check_in_range("z_hit", self.z_hit, 0.0, 1.0)
        check_in_range("z_rand", self.z_rand, 1e-9, 1.0)
        check_positive("beam_exponent", self.beam_exponent)
        check_int("max_beams", self.max_beams, 0)
        if not isinstance(self.beam_skip, bool):
            raise ValueError(f"beam_skip must be a bool, got {self.beam_skip!r}")
        check_positive("beam_skip_distance", self.beam_skip_distance, "m")
        check_in_range("beam_skip_threshold", self.beam_skip_threshold, 0.0, 1.0)
        check_in_range("beam_skip_error_threshold", self.beam_skip_error_threshold, 0.0, 1.0)
        check_nonneg("beam_skip_converged_distance", self.beam_skip_converged_distance, "m")
        check_in_range("beam_skip_converged_fraction", self.beam_skip_converged_fraction,
                       0.0, 1.0)  # fmt: skip


@dataclass(frozen=True)
class MclConfig:
    """Monte Carlo localisation (particle filter) like ROS Nav2 AMCL; see ``mcl.py``."""

    n_particles: int = 300  # [-] particle count (tracking; also global without KLD)
    # a global start (no KLD) with this many particles, kept for the episode; 0: n_particles.
    # Spread over a whole floor, 300 particles often miss the true pose (AMCL starts a global
    # localisation with max_particles, 2000 by default in Nav2)
    n_global: int = 0  # [-]
    # a global start seeds augmented MCL's long-term average w_slow with the scan fit of a
    # localised robot instead of the first scan's average over particles spread over the map:
    # the per-beam likelihood of a scan of which this fraction of beams ends on a mapped wall,
    # the rest unexplained (the z_rand floor; scan_model.explained_fit). Seeded by the spread
    # cloud, w_slow sits so low that a belief converged in the wrong room still fits better
    # than it and nothing is injected again (docs/theory.md 5.9). 0: the first scan's
    # average, as a tracking start seeds it (v0). Needs the scan model; tracking starts and
    # kidnaps are not affected
    global_fit_fraction: float = 0.0  # [-] in [0, 1]
    # after a global start, this share of each augmented-MCL injection is drawn about the
    # belief instead of over the map (a local re-spread: each pose a draw from the weighted
    # particles plus Gaussian noise of std respread_xy, respread_xy, respread_heading). The
    # cloud that wins a global start has collapsed onto the few particles nearest the truth,
    # typically 0.1-0.25 m off and as narrow as a tracking cloud; the local draws put
    # particles where the scan can pull it (docs/theory.md 5.10). The count scales with
    # augmented MCL's fit deficit (1 - w_fast / w_slow). 0: every injected particle over the
    # map (v0). Tracking starts (and so kidnaps) never re-spread
    global_respread: float = 0.0  # [-] in [0, 1]
    respread_xy: float = 0.2  # [m] position std of a re-spread pose about its particle
    respread_heading: float = 0.05  # [rad] heading std of a re-spread pose
    # a tracking filter that injects at least this share of its particles at one resampling
    # (augmented MCL's 1 - w_fast / w_slow: the scan fits far worse than it used to, as after
    # a kidnapping) counts itself lost and re-spreads global_respread's share of its
    # injections about the belief from then to the next reset, as after a global start: the
    # cloud that wins the recovery collapses as a global start's does (docs/theory.md 5.10).
    # Tracking injects at most 0.19 of the particles at a time on v1 (48 episodes of the four
    # v1 ids). At 0.3, kidnappings on v1's rooms (bench_localisation --v1, the row beside the
    # preset's): recovered 18/20 -> 20/20 (seeds 0-19, the tuning ones: 0.2-0.4 gave 17-20),
    # 37/40 -> 37/40 (seeds 20-59), median recovery 13-15 s -> 3-5 s, 95 %-ellipse coverage
    # after recovery 0.51-0.52 -> 0.96-0.99. 0: never (v0, ideal); the realistic and harsh
    # presets set 0.3 (mobrob_gym/localisation/realism.py). Needs global_respread > 0
    loss_respread: float = 0.0  # [-] in [0, 1]
    motion_noise: MotionNoiseConfig = field(default_factory=MotionNoiseConfig)
    sensors: SensorModelConfig = field(default_factory=SensorModelConfig)
    scan: LikelihoodFieldConfig = field(default_factory=LikelihoodFieldConfig)
    use_scan: bool = True
    resampler: str = "systematic"  # systematic | stratified | multinomial | residual
    resample_threshold: float = 0.5  # [-] resample when ESS / N falls below this
    # one update may not drop ESS / N below this: its log-likelihood is tempered (x beta <= 1)
    min_ess_fraction: float = 0.1  # [-] 0: never temper
    # resample (and inject) only on a step with a measurement term, as AMCL does in its laser
    # callback; off: resample whenever due, scan or not (a step between scans then reports
    # injected, still unweighted particles in its covariance)
    resample_with_measurement: bool = False
    # augmented MCL (recovery from kidnapping); alpha_slow << alpha_fast
    augmented: bool = True
    alpha_slow: float = 0.001  # [-] rate of the long-term average of the measurement likelihood
    alpha_fast: float = 0.1  # [-] rate of the short-term average
    free_space_clearance: float = 0.0  # [m] clearance of global / injected particles from walls
    # how many of injection's draws are made at once (poses and slots are i.i.d. either way:
    # these change which draws an episode gets, not their distribution; v1 pools more)
    injection_pool: int = 64  # [-] free-space poses drawn at once, handed out until spent
    slot_pool: int = 0  # [-] uniforms drawn at once for the replaced slots (0: per injection)
    # KLD-sampling (Fox 2003): the particle count adapts in [n_min, n_max] at each resampling
    kld: bool = False
    n_min: int = 100  # [-]
    n_max: int = 3000  # [-] also the particle count of a global start with KLD on
    kld_epsilon: float = 0.05  # [-] bound on the KL divergence
    kld_delta: float = 0.01  # [-] probability that the bound is exceeded
    kld_bin_xy: float = 0.5  # [m] histogram bin side
    kld_bin_theta: float = math.radians(10.0)  # [rad] histogram bin width
    # estimate: heaviest cluster when the belief is spread (see belief.py)
    cluster_radius: float = 0.5  # [m] belief std beyond which clusters are looked for
    cluster_heading: float = 0.5  # [rad] heading std beyond which clusters are looked for

    def __post_init__(self) -> None:
        check_int("n_particles", self.n_particles, 1)
        check_choice(
            "resampler", self.resampler, ("systematic", "stratified", "multinomial", "residual")
        )
        check_in_range("resample_threshold", self.resample_threshold, 0.0, 1.0)
        check_in_range("min_ess_fraction", self.min_ess_fraction, 0.0, 1.0)
        check_in_range("alpha_slow", self.alpha_slow, 0.0, 1.0)
        check_in_range("alpha_fast", self.alpha_fast, 0.0, 1.0)
        if self.augmented and not self.alpha_slow < self.alpha_fast:
            raise ValueError(
                f"alpha_slow must be < alpha_fast [-] for augmented MCL, got "
                f"{self.alpha_slow} and {self.alpha_fast}"
            )
        check_nonneg("free_space_clearance", self.free_space_clearance, "m")
        check_int("n_global", self.n_global, 0)
        check_in_range("global_fit_fraction", self.global_fit_fraction, 0.0, 1.0)
        check_in_range("global_respread", self.global_respread, 0.0, 1.0)
        check_positive("respread_xy", self.respread_xy, "m")
        check_positive("respread_heading", self.respread_heading, "rad")
        check_in_range("loss_respread", self.loss_respread, 0.0, 1.0)
        if self.loss_respread > 0.0 and self.global_respread == 0.0:
            raise ValueError(
                f"loss_respread = {self.loss_respread} [-] re-spreads global_respread's share "
                "of the injection, which is 0: set global_respread > 0 (e.g. 0.25) or "
                "loss_respread = 0"
            )
        if not isinstance(self.resample_with_measurement, bool):
            raise ValueError(
                f"resample_with_measurement must be a bool, got {self.resample_with_measurement!r}"
            )
        check_int("injection_pool", self.injection_pool, 1)
        check_int("slot_pool", self.slot_pool, 0)
        check_int("n_min", self.n_min, 1)
        check_int("n_max", self.n_max, 1)
        if self.n_max < self.n_min:
            raise ValueError(f"n_max must be >= n_min [-], got {self.n_max} < {self.n_min}")
        check_in_range("kld_epsilon", self.kld_epsilon, 1e-6, 1.0)
        check_in_range("kld_delta", self.kld_delta, 1e-9, 0.5)
        check_positive("kld_bin_xy", self.kld_bin_xy, "m")
        check_positive("kld_bin_theta", self.kld_bin_theta, "rad")
        check_positive("cluster_radius", self.cluster_radius, "m")
        check_positive("cluster_heading", self.cluster_heading, "rad")


@dataclass(frozen=True)
class LocaliserConfig:
    """Which localiser (``name``) and every localiser's parameters."""

    name: str = "mcl"  # oracle | odometry | ekf | mcl
    oracle: OracleConfig = field(default_factory=OracleConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    ekf: EkfConfig = field(default_factory=EkfConfig)
    mcl: MclConfig = field(default_factory=MclConfig)
    # gyro-aided prediction (odometry, ekf, mcl; not the oracle): the encoders give the
    # forward travel, the gyro's mean rate times dt the turn (gyro_odometry.py)
    use_gyro: bool = False

    def __post_init__(self) -> None:
        check_choice("name", self.name, LOCALISER_NAMES)
        if not isinstance(self.use_gyro, bool):
            raise ValueError(f"use_gyro must be a bool, got {self.use_gyro!r}")

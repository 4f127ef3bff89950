"""Localisation accuracy over seeded runs of the real env: tracking, global, kidnapping, EKF.

Run::

    .venv/bin/python -m benchmarks.bench_localisation                  # 20 seeds (~4 min, 2 cores)
    .venv/bin/python -m benchmarks.bench_localisation --quick          # 3 seeds, short runs
    .venv/bin/python -m benchmarks.bench_localisation --seeds 20 --json out.json \\
        --markdown docs/localisation_results.md
    .venv/bin/python -m benchmarks.bench_localisation --v1 --seeds 10   # v1: rooms, 30 s
    .venv/bin/python -m benchmarks.bench_localisation --v1 --seeds 40 --first-seed 20  # 20-59

Every run is ``gym.make("mobrob_gym/PathFollow-v0", ...)`` on the ``figure_eight`` track
(closed, ~21.3 m, looped) with the full pipeline: pymunk physics with wheel slip, encoder
odometry, 16-beam scanner against the map's walls, compass (and GPS where stated), the
localiser under test. The robot is driven by :class:`TruePosePursuit`, pure pursuit on the
**true** pose (lookahead 0.6 m, 0.5 m/s): this study measures the localisers, not a
controller, so every localiser of a seed sees the same physics trajectory. Where a table
compares localisers "on the same runs", they run side by side (:class:`SideBySide`) on one
sensor stream: the same encoder increments and the same readings.

Measurements (seed ``i`` = ``env.reset(seed=i)``; ``--seeds`` of them):

1. **Tracking** (corridor map, known start, MCL 300 particles): MCL position RMSE [m] and
   heading RMSE [deg] over the whole run; MCL's and dead reckoning's error at 1/6, 1/2 and the
   end of the run (10 / 30 / 60 s by default), for the four vehicles.
2. **Global localisation** (``start.localiser_mode = "global"``): the fraction of seeds whose
   error falls below 0.2 m within 20 s *and stays there* (checked 5 s beyond the deadline),
   and the median time to that. Rooms map (a new random floor plan per seed); and the
   symmetric map (a room equal to its 180 deg rotation, as is the figure-eight), where a run
   ends on the true pose, on the mirror pose ``2 c - p`` (c: the room's centre), or neither;
   with and without the compass (which breaks the symmetry).
3. **Kidnapping** (rooms map, tracking start, teleported at 20 s to another point of the
   path): the fraction that recover (error < 0.2 m and staying) within 30 s, augmented MCL
   (the default) and plain MCL side by side on the same runs.
4. **EKF with GPS** (0.5 m per axis at 1 Hz) and compass: position RMSE; and with a 20 s GPS
   dropout (20-40 s): RMSE before, inside and after it; dead reckoning on the same runs.

``--v1`` runs only 2 and 3 on ``mobrob_gym/PathFollow-v1`` (the realistic preset: people
walking, unmapped clutter, the localiser's map off by the map error, the realistic scanner
and gyro; MCL with the preset's parameters and 300 particles, a global start with the
preset's ``n_global``, its ``w_slow`` seeded by ``global_fit_fraction``, a share
``global_respread`` of its injection re-spread about the belief), with the v1 deadlines:
converged within 30 s, recovered within 30 s of a kidnapping at 20 s. Its global rows
(:data:`V1_GLOBAL_CASES`): the preset, the preset without the re-spread, and the same runs
started at the known pose (the reference). Both tables also say how honest the belief is
once localised: on the steps from the convergence (or recovery) time to the end of the run,
the share inside the reported 95 % ellipse (``bench_calibration.CHI2_95_2DOF``), the RMSE
and the mean reported std along the ellipse's major axis. ``--first-seed`` moves the seeds
(seeds kept out of tuning: ``--seeds 40 --first-seed 20``).

The cost of an MCL update is measured by ``benchmarks/bench_mcl.py``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

import mobrob_gym  # noqa: F401  (registers the env ids)
from benchmarks.bench_calibration import CHI2_95_2DOF, mahalanobis2
from mobrob_gym.angles import wrap_angle
from mobrob_gym.config import to_dict
from mobrob_gym.localisation import Localiser, make_localiser
from mobrob_gym.localisation.realism import LOCALISER_REALISM, deep_merge
from mobrob_gym.world.kinematics import DiffDriveOdometry

ENV_ID = "mobrob_gym/PathFollow-v0"  # every measurement's env, unless told otherwise
V1_ENV_ID = "mobrob_gym/PathFollow-v1"  # --v1: the realistic world (people, clutter, map error)
THRESHOLD = 0.2  # converged / recovered: position error below this [m]
WHEEL_BASE_ERROR = 0.03  # calibration error of the odometry model in one tracking row [-]
VEHICLES = ("differential", "tricycle_front", "tricycle_rear", "ackermann")
RMSE_TARGET = 0.10  # MCL tracking position RMSE target [m]
HEADING_TARGET = 3.0  # MCL tracking heading RMSE target [deg]


@dataclass(frozen=True)
class Horizons:
    """Simulated durations [s] of the measurements."""

    tracking: float = 60.0  # tracking run length [s]
    global_deadline: float = 20.0  # global localisation must converge by then [s]
    kidnap_time: float = 20.0  # teleport at [s]
    recovery: float = 30.0  # must recover within this after the kidnapping [s]
    ekf: float = 60.0  # EKF run length [s]
    dropout: tuple[float, float] = (20.0, 40.0)  # GPS dropout window [s]
    settle: float = 5.0  # convergence must hold this long past the deadline [s]


FULL = Horizons()
QUICK = Horizons(tracking=30.0, kidnap_time=10.0, recovery=20.0, ekf=30.0, dropout=(10.0, 20.0))
# --v1: issue 14's targets, global localisation within 30 s and kidnap recovery within 30 s
V1 = Horizons(global_deadline=30.0, kidnap_time=20.0, recovery=30.0)


# ---------------------------------------------------------------------------- the rig
class TruePosePursuit:
    """Pure pursuit on the TRUE pose (this study measures localisers, not a controller).

    Steers toward the path point ``lookahead`` [m] ahead of the true pose's projection:
    curvature ``k = 2 y / L^2`` (y: the point's lateral offset in the robot frame, L its
    distance); yaw rate ``v k`` (differential) or steering ``atan(k l)`` (steered; sign flipped
    for the rear-steered tricycle). A jump of the true pose (a kidnapping) re-finds the path
    position by a global search that prefers points whose heading agrees.
    """

    def __init__(self, lookahead: float = 0.6, speed: float = 0.5) -> None:
        self.lookahead = lookahead  # [m]
        self.speed = speed  # fraction of max_speed [-]
        self._s: float | None = None
        self._xy: tuple[float, float] | None = None

    def reset(self) -> None:
        self._s = self._xy = None

    def _locate(self, path: Any, x: float, y: float, th: float) -> float:
        s, pts = path.sample(0.05)
        d2 = (pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2
        d2 += 0.25 * (1.0 - np.cos(path.heading_at(s) - th))  # prefer the same direction
        return float(s[int(np.argmin(d2))])

    def __call__(self, env: Any) -> np.ndarray:
        path, veh, spec = env.path, env.episode_view.vehicle, env.vehicle_spec
        x, y, th = (float(v) for v in veh.pose)
        jumped = self._xy is None or math.hypot(x - self._xy[0], y - self._xy[1]) > 0.3
        if jumped:
            self._s = self._locate(path, x, y, th)
        self._s, _, _ = path.project((x, y), s_hint=self._s)
        self._xy = (x, y)
        s_goal = self._s + self.lookahead
        gx, gy = (float(v) for v in path.point_at(s_goal % path.length if path.closed else s_goal))
        dx, dy = gx - x, gy - y
        lateral = -math.sin(th) * dx + math.cos(th) * dy
        k = 2.0 * lateral / max(dx * dx + dy * dy, 1e-6)
        if spec.can_turn_in_place:
            turn = self.speed * spec.max_speed * k / spec.max_turn
        else:
            delta = math.atan(k * spec.wheel_base)
            turn = (-delta if spec.kind == "tricycle_rear" else delta) / spec.max_turn
        return np.array([self.speed, min(max(turn, -1.0), 1.0)])


class SideBySide(Localiser):
    """Several localisers on one sensor stream; ``estimate()`` is the first one's.

    Every call (``reset``, ``predict``, ``update``) is forwarded to each in turn, so all see
    the same encoder increments and readings of the same physics run.
    """

    name = "side_by_side"

    def __init__(self, localisers: Sequence[Localiser]) -> None:
        if not localisers:
            raise ValueError("SideBySide needs at least one localiser")
        self.localisers = list(localisers)

    def reset(self, pose=None, spread=None, mode="tracking") -> None:
        for loc in self.localisers:
            loc.reset(pose, spread, mode)

    def predict(self, increments: np.ndarray) -> None:
        for loc in self.localisers:
            loc.predict(increments)

    def update(self, readings: Any) -> None:
        for loc in self.localisers:
            loc.update(readings)

    def step(self, increments: np.ndarray, readings: Any):
        """Each localiser's own ``step`` (so each turns by the gyro where its config says)."""
        out = [loc.step(increments, readings) for loc in self.localisers]
        return out[0]

    def estimate(self):
        return self.localisers[0].estimate()


@dataclass
class Trace:
    """One run: times (T,) [s], true poses (T, 3), each localiser's estimates (T, 3) and
    reported position covariances (T, 2, 2) [m^2]."""

    t: np.ndarray
    true: np.ndarray
    est: dict[str, np.ndarray]
    bounds: tuple[float, float, float, float]  # the map's [m]
    cov: dict[str, np.ndarray] = field(default_factory=dict)

    def inside_95(self, name: str) -> np.ndarray:
        """Whether the true position lies in localiser ``name``'s reported 95 % ellipse
        (T,) bool: the error's squared Mahalanobis distance under ``cov[:2, :2]`` at most
        ``bench_calibration.CHI2_95_2DOF`` (5.991)."""
        delta = self.est[name][:, :2] - self.true[:, :2]
        return mahalanobis2(delta, self.cov[name]) <= CHI2_95_2DOF

    def major_sd(self, name: str) -> np.ndarray:
        """Localiser ``name``'s reported position std along its ellipse's major axis (T,) [m]."""
        return np.sqrt(np.linalg.eigvalsh(self.cov[name])[:, -1])

    def honesty_after(self, name: str, t_from: float | None, prefix: str = "") -> dict[str, Any]:
        """How honest localiser ``name`` is on the steps from ``t_from`` [s] on (None: no
        step): their count ``n_after``, the count inside its 95 % ellipse ``inside_after``,
        the sum of squared position errors ``sse_after`` [m^2] and of the major-axis std
        ``sd_after`` [m]; keys prefixed ``prefix`` (what :func:`after_convergence` pools)."""
        after = self.t >= (math.inf if t_from is None else t_from) - 1e-9
        return {
            f"{prefix}n_after": int(after.sum()),
            f"{prefix}inside_after": int(self.inside_95(name)[after].sum()),
            f"{prefix}sse_after": float(np.sum(self.pos_error(name)[after] ** 2)),
            f"{prefix}sd_after": float(np.sum(self.major_sd(name)[after])),
        }

    def pos_error(self, name: str) -> np.ndarray:
        """Position error (T,) [m] of localiser ``name``."""
        d = self.est[name][:, :2] - self.true[:, :2]
        return np.hypot(d[:, 0], d[:, 1])

    def heading_error(self, name: str) -> np.ndarray:
        """Wrapped heading error (T,) [rad] of localiser ``name``."""
        return wrap_angle(self.est[name][:, 2] - self.true[:, 2])

    def at(self, values: np.ndarray, t: float) -> float:
        """``values`` at the step nearest to time ``t`` [s]."""
        return float(values[int(np.argmin(np.abs(self.t - t)))])


def run_episode(
    env_kwargs: Mapping[str, Any],
    seed: int,
    horizon: float,
    extras: Mapping[str, Mapping[str, Any]] | None = None,
    primary: str = "primary",
    wheel_base_error: float = 0.0,
    env_id: str = ENV_ID,
) -> Trace:
    """Drive one seeded episode for ``horizon`` [s] and record every localiser's estimate.

    ``env_kwargs`` go to ``gym.make(env_id, ...)`` (their localiser is recorded as
    ``primary``); ``extras`` maps names to ``LocaliserConfig`` mappings of further localisers
    run side by side, each merged over the env's own localiser config (so on v1 they keep the
    realism preset's parameters), given the map the env's localiser has (with v1's map
    error), and started as the env starts its own (tracking about the nominal start with
    ``start.spread``, or global). Terminations are ignored (a closed path is looped).
    ``wheel_base_error`` [-] (differential drive only): every localiser, the env's included
    (then rebuilt here), uses a wheel base ``(1 + error)`` times the true one (a calibration
    error of the odometry model; the physics is unchanged).
    """
    env = gym.make(env_id, **env_kwargs).unwrapped
    env.reset(seed=seed)
    ep = env.episode_view
    model = ep.vehicle.odometry
    own = to_dict(env.config.localiser)
    configs: dict[str, Any] = {k: deep_merge(own, v) for k, v in (extras or {}).items()}
    locs: list[Localiser] = [ep.localiser]
    if wheel_base_error:
        if not isinstance(model, DiffDriveOdometry):
            raise ValueError("wheel_base_error needs the differential vehicle")
        model = DiffDriveOdometry(model.wheel_base * (1.0 + wheel_base_error))
        configs = {primary: env.config.localiser, **configs}
        locs = []
    for k, cfg in enumerate(configs.values()):
        rng = np.random.default_rng([seed, 1000 + k])
        loc = make_localiser(None, model, ep.localiser_map, ep.sensors.scanner, cfg, rng)
        if env.config.start.localiser_mode == "global":
            loc.reset(None, None, mode="global")
        else:
            loc.reset(np.asarray(ep.nominal_start), np.asarray(env.config.start.spread))
        loc.update(ep.readings)
        locs.append(loc)
    names = [primary, *(n for n in configs if n != primary)]
    env.use_localiser(SideBySide(locs))
    ctrl = TruePosePursuit()
    n = round(horizon / env.control_dt)
    t = np.empty(n)
    true = np.empty((n, 3))
    est = {name: np.empty((n, 3)) for name in names}
    cov = {name: np.empty((n, 2, 2)) for name in names}
    for i in range(n):
        _, _, _, _, info = env.step(ctrl(env))
        t[i] = info["t"]
        true[i] = info["true_pose"]
        for name, loc in zip(names, locs, strict=True):
            e = loc.estimate()
            est[name][i] = e.pose
            cov[name][i] = e.cov[:2, :2]
    env.close()
    return Trace(t, true, est, tuple(float(b) for b in ep.map.bounds), cov)


def settle_time(t: np.ndarray, err: np.ndarray, t_from: float, deadline: float) -> float | None:
    """Seconds after ``t_from`` from which ``err < THRESHOLD`` at every later step of the
    trace, if that time is at most ``deadline`` [s] after ``t_from``; else None."""
    after = t >= t_from - 1e-9
    bad = np.nonzero(after & (err >= THRESHOLD))[0]
    first = int(np.argmax(after))
    i = first if bad.size == 0 else int(bad[-1]) + 1
    if i >= t.size or t[i] - t_from > deadline + 1e-9:
        return None
    return max(float(t[i] - t_from), 0.0)


def _base(**overrides: Any) -> dict[str, Any]:
    kw: dict[str, Any] = {
        "track": "figure_eight",
        "map": "corridor",
        "localiser": {"name": "mcl", "mcl": {"n_particles": 300}},
        "sensors": {"scanner": {"n_beams": 16}},
        "episode": {"corridor_margin": 100.0, "terminate_on_collision": False},
    }
    kw.update(overrides)
    return kw


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


# ---------------------------------------------------------------------------- measurements
def measure_tracking(
    vehicle: str,
    seeds: Sequence[int],
    h: Horizons = FULL,
    use_compass: bool = True,
    wheel_base_error: float = 0.0,
) -> dict[str, Any]:
    """MCL RMSE and MCL / dead-reckoning errors at three times, on the same runs.

    ``wheel_base_error``: see :func:`run_episode` (both localisers get the wrong model)."""
    marks = (h.tracking / 6.0, h.tracking / 2.0, h.tracking)
    kw = _base(vehicle=vehicle)
    kw["sensors"] = {**kw["sensors"], "use_compass": use_compass}
    dead = {"odometry": {"name": "odometry"}}
    rows = []
    for seed in seeds:
        tr = run_episode(kw, seed, h.tracking, dead, wheel_base_error=wheel_base_error)
        mcl, dr = tr.pos_error("primary"), tr.pos_error("odometry")
        rows.append(
            {
                "seed": seed,
                "mcl_rmse": _rms(mcl),
                "mcl_heading_rmse_deg": math.degrees(_rms(tr.heading_error("primary"))),
                "mcl_at": [tr.at(mcl, m) for m in marks],
                "dr_at": [tr.at(dr, m) for m in marks],
                "dr_max": float(dr.max()),
            }
        )
    label = vehicle if use_compass else f"{vehicle}, no compass"
    if wheel_base_error:
        label += f", wheel base {100 * wheel_base_error:+.0f} % in the model"
    return {"vehicle": label, "marks": marks, "runs": rows}


def measure_global(
    map_kind: str,
    seeds: Sequence[int],
    h: Horizons = FULL,
    use_compass: bool = True,
    mcl: Mapping[str, Any] | None = None,
    env_id: str = ENV_ID,
    mode: str = "global",
) -> dict[str, Any]:
    """Global localisation: convergence time per seed; on a symmetric map, true vs mirror;
    and how honest the belief is once converged: on the steps from the convergence time to
    the end of the run (``h.global_deadline + h.settle``), the count inside the reported
    95 % ellipse, the sum of squared position errors and the sum of the reported std along
    the ellipse's major axis (per run: ``n_after``, ``inside_after``, ``sse_after`` [m^2],
    ``sd_after`` [m]; 0 steps when the run did not converge).

    ``mcl``: overrides of ``MclConfig`` (default: 300 particles, the rest as the env's
    preset has it). ``mode`` "tracking": the same runs started at the known pose instead
    (the reference for the coverage; they converge at once).
    """
    horizon = h.global_deadline + h.settle
    mcl = {"n_particles": 300, **(mcl or {})}
    kw = _base(map=map_kind, start={"localiser_mode": mode})
    kw["localiser"] = {"name": "mcl", "mcl": mcl}
    kw["sensors"] = {**kw["sensors"], "use_compass": use_compass}
    rows = []
    for seed in seeds:
        tr = run_episode(kw, seed, horizon, env_id=env_id)
        err = tr.pos_error("primary")
        xmin, ymin, xmax, ymax = tr.bounds
        mirror = np.array([xmin + xmax, ymin + ymax]) - tr.true[:, :2]
        d = tr.est["primary"][:, :2] - mirror
        mirror_err = np.hypot(d[:, 0], d[:, 1])
        end = "true" if err[-1] < THRESHOLD else "mirror" if mirror_err[-1] < THRESHOLD else "lost"
        t_converge = settle_time(tr.t, err, 0.0, h.global_deadline)
        rows.append(
            {
                "seed": seed,
                "t_converge": t_converge,
                "t_mirror": settle_time(tr.t, mirror_err, 0.0, h.global_deadline),
                "final_error": float(err[-1]),
                "end": end,
                **tr.honesty_after("primary", t_converge),
            }
        )
    tweaks = ", ".join(f"{k}={v}" for k, v in mcl.items() if k != "n_particles")
    return {
        "map": map_kind,
        "use_compass": use_compass,
        "mcl": f"N={mcl['n_particles']}" + (f", {tweaks}" if tweaks else ""),
        "mode": mode,
        "runs": rows,
    }


def measure_kidnap(
    seeds: Sequence[int],
    h: Horizons = FULL,
    map_kind: str = "rooms",
    env_id: str = ENV_ID,
    extras: Mapping[str, Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Kidnapped at ``h.kidnap_time``: recovery time of augmented and plain MCL, same runs
    (and of the ``extras``, named ``LocaliserConfig`` mappings merged over the env's, run
    side by side with their own generators, so the env's localiser is not changed by them);
    for each but plain MCL also the steps after its recovery as :func:`measure_global`
    counts them after convergence (``n_after``, ``inside_after``, ``sse_after``,
    ``sd_after``; an extra's keys prefixed ``<name>_``)."""
    horizon = h.kidnap_time + h.recovery + h.settle
    kw = _base(map=map_kind, scenario={"kidnap_time": h.kidnap_time})
    plain = {"name": "mcl", "mcl": {"n_particles": 300, "augmented": False}}
    side = {"plain": plain, **(extras or {})}
    rows = []
    for seed in seeds:
        tr = run_episode(kw, seed, horizon, side, primary="augmented", env_id=env_id)
        jump = np.hypot(*np.diff(tr.true[:, :2], axis=0).T)
        i = int(np.argmax(jump)) + 1
        row: dict[str, Any] = {"seed": seed, "kidnap_t": float(tr.t[i]), "jump": float(jump.max())}
        for name in ("augmented", *side):
            err = tr.pos_error(name)
            row[f"{name}_before"] = float(err[i - 1])
            rec = row[f"{name}_recover"] = settle_time(tr.t, err, float(tr.t[i]), h.recovery)
            if name == "plain":
                continue
            pre = "" if name == "augmented" else f"{name}_"
            row.update(tr.honesty_after(name, None if rec is None else float(tr.t[i]) + rec, pre))
        rows.append(row)
    return {"map": map_kind, "runs": rows, "extras": list(extras or {})}


EKF_TUNED = {"a_rel": 0.01, "a_abs": 0.001}  # motion noise near the simulated odometry's
EKF_EXTRAS = {
    "ekf_tuned": {"name": "ekf", "ekf": {"motion_noise": EKF_TUNED}},
    "odometry": {"name": "odometry"},
}
EKF_NAMES = {
    "ekf": "EKF (default motion noise)",
    "ekf_tuned": "EKF (a_rel=0.01, a_abs=0.001 m)",
    "odometry": "dead reckoning",
}


def measure_ekf(seeds: Sequence[int], h: Horizons = FULL, dropout: bool = False) -> dict[str, Any]:
    """EKF with GPS (0.5 m, 1 Hz) and compass; optionally a GPS dropout window."""
    kw = _base(
        localiser={"name": "ekf"},
        sensors={"use_gps": True, "gps": {"std": 0.5, "rate_hz": 1.0}},
    )
    if dropout:
        kw["scenario"] = {"gps_dropouts": (tuple(h.dropout),)}
    t0, t1 = h.dropout
    rows = []
    for seed in seeds:
        tr = run_episode(kw, seed, h.ekf, EKF_EXTRAS, primary="ekf")
        row: dict[str, Any] = {"seed": seed}
        for name in EKF_NAMES:
            err = tr.pos_error(name)
            row[f"{name}_rmse"] = _rms(err)
            row[f"{name}_before"] = _rms(err[tr.t < t0])
            row[f"{name}_inside"] = _rms(err[(tr.t >= t0) & (tr.t < t1)])
            row[f"{name}_after"] = _rms(err[tr.t >= t1])
            row[f"{name}_max_inside"] = float(err[(tr.t >= t0) & (tr.t < t1)].max())
        rows.append(row)
    return {"dropout": tuple(h.dropout) if dropout else None, "runs": rows}


# ---------------------------------------------------------------------------- tables
def _col(runs: Sequence[Mapping[str, Any]], key: str, i: int | None = None) -> np.ndarray:
    return np.array([r[key] if i is None else r[key][i] for r in runs], dtype=float)


def _ms(x: np.ndarray, digits: int = 3) -> str:
    return f"{x.mean():.{digits}f} ({x.max():.{digits}f})"


def _frac(hits: Sequence[bool]) -> str:
    return f"{sum(hits)}/{len(hits)} ({100.0 * sum(hits) / max(len(hits), 1):.0f} %)"


def _median(times: Sequence[float | None]) -> str:
    got = [t for t in times if t is not None]
    return f"{np.median(got):.1f}" if got else "-"


def table_tracking(results: Sequence[Mapping[str, Any]]) -> str:
    m = [f"{v:.0f} s" for v in results[0]["marks"]]
    lines = [
        "| vehicle | MCL pos RMSE [m] | MCL heading RMSE [deg] | MCL err "
        + " / ".join(m)
        + " [m] | DR err "
        + " / ".join(m)
        + " [m] | DR max [m] | DR / MCL at end |",
        "|---|---|---|---|---|---|---|",
    ]
    for res in results:
        runs = res["runs"]
        mcl_at = [_col(runs, "mcl_at", i).mean() for i in range(3)]
        dr_at = [_col(runs, "dr_at", i).mean() for i in range(3)]
        ratio = dr_at[2] / max(mcl_at[2], 1e-9)
        lines.append(
            f"| {res['vehicle']} | {_ms(_col(runs, 'mcl_rmse'))} | "
            f"{_ms(_col(runs, 'mcl_heading_rmse_deg'), 2)} | "
            + " / ".join(f"{v:.3f}" for v in mcl_at)
            + " | "
            + " / ".join(f"{v:.3f}" for v in dr_at)
            + f" | {_col(runs, 'dr_max').mean():.3f} | {ratio:.1f}x |"
        )
    return "\n".join(lines)


def after_convergence(
    runs: Sequence[Mapping[str, Any]], prefix: str = ""
) -> tuple[float, float, float]:
    """The 95 %-ellipse coverage, the position RMSE [m] and the mean reported major-axis
    std [m] over the steps after convergence, pooled over the runs of
    :func:`measure_global` (or after recovery, :func:`measure_kidnap`; ``prefix`` an
    extra's ``<name>_``); NaN when none converged."""
    n = sum(r.get(f"{prefix}n_after", 0) for r in runs)
    if n == 0:
        return math.nan, math.nan, math.nan
    inside = sum(r[f"{prefix}inside_after"] for r in runs)
    sd = sum(r[f"{prefix}sd_after"] for r in runs) / n
    return inside / n, math.sqrt(sum(r[f"{prefix}sse_after"] for r in runs) / n), sd


def table_global(results: Sequence[Mapping[str, Any]], deadline: float) -> str:
    lines = [
        f"| map | compass | MCL | converged to true pose within {deadline:.0f} s "
        "| median time [s] | ended on true / mirror / neither "
        "| after convergence: 95 % coverage (RMSE [m], mean sd [m]) |",
        "|---|---|---|---|---|---|---|",
    ]
    for res in results:
        runs = res["runs"]
        ends = [r["end"] for r in runs]
        cover, err, sd = after_convergence(runs)
        start = " (known start)" if res.get("mode") == "tracking" else ""
        lines.append(
            f"| {res['map']} | {'on' if res['use_compass'] else 'off'} | {res['mcl']}{start} | "
            f"{_frac([r['t_converge'] is not None for r in runs])} | "
            f"{_median([r['t_converge'] for r in runs])} | "
            f"{ends.count('true')} / {ends.count('mirror')} / {ends.count('lost')} | "
            f"{cover:.3f} ({err:.3f}, {sd:.3f}) |"
        )
    return "\n".join(lines)


def table_kidnap(result: Mapping[str, Any], recovery: float) -> str:
    runs = result["runs"]
    lines = [
        f"| MCL | error before kidnap [m] | recovered within {recovery:.0f} s | "
        "median recovery time [s] | after recovery: 95 % coverage (RMSE [m], mean sd [m]) |",
        "|---|---|---|---|---|",
    ]
    for name in ("augmented", "plain", *result.get("extras", ())):
        rec = [r[f"{name}_recover"] for r in runs]
        after = "-"
        pre = "" if name == "augmented" else f"{name}_"
        if name != "plain" and f"{pre}n_after" in runs[0]:
            after = "{:.3f} ({:.3f}, {:.3f})".format(*after_convergence(runs, pre))
        lines.append(
            f"| {name} | {_ms(_col(runs, f'{name}_before'))} | "
            f"{_frac([t is not None for t in rec])} | {_median(rec)} | {after} |"
        )
    return "\n".join(lines)


def table_ekf(nominal: Mapping[str, Any], dropout: Mapping[str, Any]) -> str:
    t0, t1 = dropout["dropout"]
    lines = [
        f"| run | localiser | RMSE whole run [m] | before {t0:.0f} s | {t0:.0f}-{t1:.0f} s "
        "(max) | after |",
        "|---|---|---|---|---|---|",
    ]
    for label, res in (("GPS 1 Hz", nominal), (f"GPS, dropout {t0:.0f}-{t1:.0f} s", dropout)):
        for name in EKF_NAMES:
            runs = res["runs"]
            c = {k: _col(runs, f"{name}_{k}").mean() for k in ("rmse", "before", "inside", "after")}
            mx = _col(runs, f"{name}_max_inside").mean()
            lines.append(
                f"| {label} | {EKF_NAMES[name]} | {c['rmse']:.3f} | "
                f"{c['before']:.3f} | {c['inside']:.3f} ({mx:.3f}) | {c['after']:.3f} |"
            )
    return "\n".join(lines)


# ---------------------------------------------------------------------------- main
@dataclass
class Report:
    """Every measurement's raw per-seed results (for ``--json``) and the wall time [s]."""

    seeds: list[int]
    horizons: Horizons
    tracking: list[dict[str, Any]] = field(default_factory=list)
    global_: list[dict[str, Any]] = field(default_factory=list)
    kidnap: dict[str, Any] | None = None
    ekf: dict[str, Any] | None = None
    ekf_dropout: dict[str, Any] | None = None
    wall_s: dict[str, float] = field(default_factory=dict)

    def markdown(self) -> str:
        h = self.horizons
        n = len(self.seeds)
        out = [
            f"### Tracking, corridor map, {h.tracking:.0f} s, {n} seeds "
            "(mean (worst seed); errors at times: mean)",
            "",
            table_tracking(self.tracking),
            "",
            f"### Global localisation, {n} seeds",
            "",
            table_global(self.global_, h.global_deadline),
            "",
            f"### Kidnapping at {h.kidnap_time:.0f} s, rooms map, {n} seeds, same runs",
            "",
            table_kidnap(self.kidnap, h.recovery),
            "",
            f"### EKF with GPS (0.5 m, 1 Hz) and compass, {h.ekf:.0f} s, {n} seeds (mean)",
            "",
            table_ekf(self.ekf, self.ekf_dropout),
        ]
        return "\n".join(out) + "\n"


GLOBAL_CASES: tuple[tuple[str, bool, dict[str, Any]], ...] = (
    ("rooms", True, {}),
    ("rooms", True, {"augmented": False}),
    ("rooms", True, {"kld": True}),
    ("rooms", True, {"resample_threshold": 0.9}),
    ("rooms", True, {"n_particles": 3000}),
    ("symmetric", True, {}),
    ("symmetric", False, {}),
    ("symmetric", False, {"n_particles": 3000}),
)


def run_all(seeds: Sequence[int], h: Horizons, log: Callable[[str], None] = print) -> Report:
    """Every measurement of the module docstring over ``seeds``."""
    rep = Report(list(seeds), h)

    def timed(label: str, fn: Callable[[], Any]) -> Any:
        t = time.perf_counter()
        out = fn()
        rep.wall_s[label] = time.perf_counter() - t
        log(f"  {label}: {rep.wall_s[label]:.0f} s")
        return out

    for v in VEHICLES:
        rep.tracking.append(timed(f"tracking {v}", lambda v=v: measure_tracking(v, seeds, h)))
    rep.tracking.append(
        timed("tracking no compass", lambda: measure_tracking(VEHICLES[0], seeds, h, False))
    )
    rep.tracking.append(
        timed(
            "tracking wheel base error",
            lambda: measure_tracking(VEHICLES[0], seeds, h, wheel_base_error=WHEEL_BASE_ERROR),
        )
    )
    for map_kind, compass, mcl in GLOBAL_CASES:
        rep.global_.append(
            timed(
                f"global {map_kind} compass={compass} {mcl}",
                lambda m=map_kind, c=compass, o=mcl: measure_global(m, seeds, h, c, o),
            )
        )
    rep.kidnap = timed("kidnap", lambda: measure_kidnap(seeds, h))
    rep.ekf = timed("ekf", lambda: measure_ekf(seeds, h))
    rep.ekf_dropout = timed("ekf dropout", lambda: measure_ekf(seeds, h, dropout=True))
    return rep


# --v1's rows of the global table: (MclConfig overrides, start mode); the first is the preset
V1_GLOBAL_CASES: tuple[tuple[dict[str, Any], str], ...] = (
    ({}, "global"),
    # without the local re-spread (before it; the re-spread after a loss needs it, so off too)
    ({"global_respread": 0.0, "loss_respread": 0.0}, "global"),
    ({}, "tracking"),  # the same runs started at the known pose: the coverage's reference
)


# --v1's extra rows of the kidnap table: the preset's MCL without the re-spread after a loss
# (MclConfig.loss_respread; 0.3 in the preset since 2026-12-18: the row shows what it buys),
# side by side with the env's own
V1_KIDNAP_EXTRAS: dict[str, dict[str, Any]] = {
    "loss_respread=0": {"name": "mcl", "mcl": {"loss_respread": 0.0}},
}


def run_v1(seeds: Sequence[int], h: Horizons = V1, log: Callable[[str], None] = print) -> Report:
    """Global localisation and kidnap recovery on ``rooms`` in the v1 world
    (``V1_ENV_ID``: its realistic preset, people, clutter, map error; MCL as the preset runs
    it, 300 particles tracking; a global start with the preset's ``n_global``); the global
    rows of :data:`V1_GLOBAL_CASES`."""
    rep = Report(list(seeds), h)
    preset = LOCALISER_REALISM["realistic"]["mcl"]
    for over, mode in V1_GLOBAL_CASES:
        t = time.perf_counter()
        g = measure_global("rooms", seeds, h, mcl=over, env_id=V1_ENV_ID, mode=mode)
        if mode == "global":
            keys = ("global_fit_fraction", "global_respread", "loss_respread")
            named = {k: preset[k] for k in keys if k in preset and k not in over}
            if preset.get("n_global"):  # the preset's global start keeps its own count
                g["mcl"] += f" (global start: {preset['n_global']})"
            g["mcl"] += "".join(f", {k}={v}" for k, v in named.items())
        rep.global_.append(g)
        label = f"{mode} rooms v1 {over}"
        rep.wall_s[label] = time.perf_counter() - t
        log(f"  {label}: {rep.wall_s[label]:.0f} s")
    t = time.perf_counter()
    rep.kidnap = measure_kidnap(seeds, h, env_id=V1_ENV_ID, extras=V1_KIDNAP_EXTRAS)
    rep.wall_s["kidnap v1"] = time.perf_counter() - t
    log(f"  kidnap v1: {rep.wall_s['kidnap v1']:.0f} s")
    return rep


def _seed_range(seeds: Sequence[int]) -> str:
    return f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}-{seeds[-1]}"


def markdown_v1(rep: Report) -> str:
    """The tables of :func:`run_v1`."""
    h, n = rep.horizons, len(rep.seeds)
    return "\n".join([
        f"### Global localisation, rooms map, v1 world, {n} seeds ({_seed_range(rep.seeds)})",
        "",
        table_global(rep.global_, h.global_deadline),
        "",
        f"### Kidnapping at {h.kidnap_time:.0f} s, rooms map, v1 world, {n} seeds "
        f"({_seed_range(rep.seeds)}), same runs",
        "",
        table_kidnap(rep.kidnap, h.recovery),
    ]) + "\n"  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seeds", type=int, default=None, help="number of seeds (default 20)")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds from this one (default 0)")
    ap.add_argument("--quick", action="store_true", help="3 seeds and shorter runs")
    ap.add_argument(
        "--v1", action="store_true", help="only global and kidnap on rooms, v1 world, 30 s"
    )
    ap.add_argument("--json", metavar="FILE", help="write the per-seed results as JSON")
    ap.add_argument("--markdown", metavar="FILE", help="also write the tables to FILE")
    args = ap.parse_args(argv)
    n = args.seeds if args.seeds is not None else (3 if args.quick else 20)
    if n < 1:
        ap.error(f"--seeds must be >= 1, got {n}")
    h = V1 if args.v1 else QUICK if args.quick else FULL
    t = time.perf_counter()
    print(f"localisation benchmark: {n} seeds from {args.first_seed}, horizons {asdict(h)}",
          file=sys.stderr)  # fmt: skip
    log = lambda s: print(s, file=sys.stderr, flush=True)  # noqa: E731
    seeds = range(args.first_seed, args.first_seed + n)
    rep = run_v1(seeds, h, log) if args.v1 else run_all(seeds, h, log=log)
    text = markdown_v1(rep) if args.v1 else rep.markdown()
    print(text)
    print(f"total wall time {time.perf_counter() - t:.0f} s", file=sys.stderr)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "seeds": rep.seeds,
                    "horizons": asdict(h),
                    "tracking": rep.tracking,
                    "global": rep.global_,
                    "kidnap": rep.kidnap,
                    "ekf": rep.ekf,
                    "ekf_dropout": rep.ekf_dropout,
                    "wall_s": rep.wall_s,
                },
                f,
                indent=1,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

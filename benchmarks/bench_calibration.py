"""Is the belief honest? Localisation error and 95 %-ellipse coverage over whole episodes.

A follower (``baselines.make_controller(CONTROLLER, env)``, ``--controller``, default the PID
follower) drives on the **estimate** of the localiser under test, as a robot would, over
whole episodes (the env's own time limit, or until the episode ends). Per step the true
pose, the estimate and its covariance are read through ``env.unwrapped.episode_view``.
Reported per localiser (over all steps of all episodes):

- ``rmse`` [m], ``p99`` [m]: RMS and 99th percentile of the position error;
- ``losses_per_h``: loss events (the error rising above ``LOSS_THRESHOLD`` = 0.5 m; one
  event per crossing) per hour of simulated time;
- ``coverage``: fraction of steps where the true position lies inside the reported 95 %
  ellipse, the error's squared Mahalanobis distance under ``estimate.cov[:2, :2]`` at most
  ``CHI2_95_2DOF`` = 5.991 (a calibrated belief: about 0.95; the target band 0.90-0.98);
- ``coverage_scan``: the same over the steps that brought a new scan only (``readings.ranges``
  not None; NaN without a scanner). With a scanner slower than the control rate most steps
  bring none, and on those a particle filter's estimate may hold particles no measurement has
  weighted yet (augmented MCL's injected ones), whose spread widens the reported ellipse far
  beyond the error; ``coverage`` pools both kinds of step, this one shows the belief on the
  steps where it was weighted;
- ``sd_ratio``: the median over steps of the reported position std along the ellipse's major
  axis, divided by the RMS error (near 1 for a belief as wide as its errors; far above 1: a
  belief that covers by being much too wide);
- ``heading_rmse`` [rad], ``success`` (fraction of episodes that reached the end),
  ``episodes``, ``hours`` of simulated time;
- ``cross_track_rms`` [m]: RMS of the true cross-track error (``info["cross_track_error"]``)
  over all steps: what the controller achieves on this localiser (with ``oracle``: on the
  truth), and ``person_collisions``: the fraction of episodes with a collision with a person.

``--motion`` also prints :func:`motion_residuals`: how the true motion of each step differs
from the odometry equations' (sideways in turns, sideways slip, the wheels' scale error, the
gyro's error), the measurements behind the Gaussian localisers' motion noise.

A localiser spec is a name with optional flags after colons: ``mcl``, ``mcl:nocompass``
(``mcl.sensors.use_compass`` off), ``odometry:nogyro`` / ``odometry:gyro``
(``use_gyro``), ``oracle`` (the truth, the controller's reference), e.g. ``--localisers mcl
mcl:nocompass ekf odometry odometry:nogyro``.
``--realism LEVEL`` composes ``SENSOR_REALISM[LEVEL]`` (as ``sensors=``) and
``localiser_realism(LEVEL, vehicle)`` (under the spec's localiser config), for env ids whose
presets do not do it themselves (the v0 ids)::

    python -m benchmarks.bench_calibration --env-id mobrob_gym/PathFollow-v0 --realism realistic \\
        --localisers mcl mcl:nocompass ekf odometry odometry:nogyro --seeds 3 \\
        --tracks figure_eight slalom hairpin
    python -m benchmarks.bench_calibration --env-kwargs '{"scenario": "ice"}' --seeds 2
    python -m benchmarks.bench_calibration --env-id mobrob_gym/PathFollowAckermann-v1 \
        --localisers oracle mcl mcl:compass ekf odometry odometry:nogyro --seeds 2
    python -m benchmarks.bench_calibration --env-id mobrob_gym/PathFollow-v1 \
        --controller pure_pursuit --localisers oracle mcl --seeds 2
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

import mobrob_gym  # noqa: F401  (registers the ids)
from baselines import make_controller
from mobrob_gym.angles import wrap_angle
from mobrob_gym.localisation.realism import LOCALISER_REALISM, deep_merge, localiser_realism
from mobrob_gym.sensors.realism import SENSOR_REALISM

LOSS_THRESHOLD = 0.5  # [m] an error above this is a loss of localisation
CHI2_95_2DOF = 5.991  # [-] 95 % quantile of chi-square with 2 degrees of freedom
FLAGS = {
    "nocompass": lambda name: {name: {"sensors": {"use_compass": False}}},
    "compass": lambda name: {name: {"sensors": {"use_compass": True}}},
    "nogyro": lambda name: {"use_gyro": False},
    "gyro": lambda name: {"use_gyro": True},
}


# -- metrics (pure functions of the recorded arrays) -------------------------------------------
def position_errors(true_xy: np.ndarray, est_xy: np.ndarray) -> np.ndarray:
    """Position error ``(T,)`` [m] of estimates ``(T, 2)`` against the truth ``(T, 2)``."""
    d = np.asarray(est_xy, float) - np.asarray(true_xy, float)
    return np.hypot(d[:, 0], d[:, 1])


def rmse(errors: np.ndarray) -> float:
    """Root mean square of ``errors`` (NaN when empty)."""
    e = np.asarray(errors, float)
    return float(np.sqrt(np.mean(e * e))) if e.size else math.nan


def loss_events(errors: np.ndarray, threshold: float = LOSS_THRESHOLD) -> int:
    """How often ``errors`` (one episode, in step order) rise above ``threshold``: one event
    per crossing from at or below to above (an episode that starts above counts one)."""
    above = np.asarray(errors, float) > threshold
    if not above.size:
        return 0
    return int(above[0]) + int(np.count_nonzero(above[1:] & ~above[:-1]))


def mahalanobis2(delta: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Squared Mahalanobis distances ``(T,)`` of errors ``(T, 2)`` under covariances
    ``(T, 2, 2)``; a singular covariance gives inf (unless the error is exactly zero)."""
    d = np.asarray(delta, float)
    c = np.asarray(cov, float)
    det = c[:, 0, 0] * c[:, 1, 1] - c[:, 0, 1] * c[:, 1, 0]
    q = c[:, 1, 1] * d[:, 0] ** 2 - (c[:, 0, 1] + c[:, 1, 0]) * d[:, 0] * d[:, 1]
    q = q + c[:, 0, 0] * d[:, 1] ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        m2 = q / det
    m2 = np.where(det > 0.0, m2, np.where(np.all(d == 0.0, axis=1), 0.0, np.inf))
    return m2


def coverage(delta: np.ndarray, cov: np.ndarray, chi2: float = CHI2_95_2DOF) -> float:
    """Fraction of steps whose error ``(T, 2)`` lies inside the ellipse ``m2 <= chi2`` of its
    covariance ``(T, 2, 2)`` (the reported 95 % ellipse for ``chi2`` = 5.991)."""
    m2 = mahalanobis2(delta, cov)
    return float(np.mean(m2 <= chi2)) if m2.size else math.nan


# -- running ------------------------------------------------------------------------------------
def localiser_config(
    spec: str, realism: str | None, vehicle: str = "differential"
) -> dict[str, Any]:
    """The ``localiser=`` mapping of a spec ``name[:flag...]`` (see the module docstring), over
    ``localiser_realism(realism, vehicle)`` when ``realism`` is given."""
    name, *flags = spec.split(":")
    preset = localiser_realism(realism, vehicle) if realism else {}
    cfg: dict[str, Any] = deep_merge(preset, {"name": name})
    for flag in flags:
        if flag not in FLAGS:
            raise ValueError(f"unknown localiser flag {flag!r} in {spec!r}; valid: {sorted(FLAGS)}")
        cfg = deep_merge(cfg, FLAGS[flag](name))
    return cfg


def run_episode(
    env_id: str, kwargs: Mapping[str, Any], seed: int, controller: str = "pid"
) -> dict[str, Any]:
    """One episode, ``controller`` driving on the estimate: per step ``t``, ``true`` (T, 3),
    ``est`` (T, 3), ``cov`` (T, 3, 3), ``cross_track`` (T,) [m] (true); the odometry's view
    of each step, ``forward`` (T,) [m] (the encoders' travel) and ``turn`` (T,) [rad] (the
    gyro's, or the encoders' without a gyro); ``scan`` (T,) bool: whether the step brought a
    new scan; the true ``start`` pose (3,); whether it ended in success and whether it hit a
    person."""
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    ctrl = make_controller(controller, env)
    dt = float(env.unwrapped.control_dt)
    start = np.array(env.unwrapped.episode_view.true_pose)
    t, true, est, cov, xte, fwd, turn, scan = [], [], [], [], [], [], [], []
    success = person = False
    while True:
        action, _ = ctrl.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        view = env.unwrapped.episode_view
        t.append(view.t)
        true.append(view.true_pose)
        est.append(np.array(view.estimate.pose))
        cov.append(np.array(view.estimate.cov))
        xte.append(float(info["cross_track_error"]))
        scan.append(getattr(view.readings, "ranges", None) is not None)
        enc_turn = view.yaw_rate * dt  # the encoders' (dx, dtheta) -> travel along the heading
        fwd.append(view.speed * dt / math.cos(enc_turn))
        gyro = getattr(view.readings, "gyro", None)
        turn.append(enc_turn if gyro is None else float(gyro) * float(view.readings.dt))
        person = person or bool(info.get("collision_person", False))
        if term or trunc:
            success = bool(info.get("is_success", False))
            break
    env.close()
    return {"t": np.array(t), "true": np.array(true), "est": np.array(est),
            "cov": np.array(cov), "cross_track": np.array(xte), "success": success,
            "person": person, "start": start, "forward": np.array(fwd),
            "turn": np.array(turn), "scan": np.array(scan, bool)}  # fmt: skip


def motion_residuals(episodes: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """How the true motion of each step differs from the odometry equations' (the lecture's
    update: turn, then move ``forward`` along the *new* heading), over ``episodes`` of
    :func:`run_episode`: the true displacement in the frame of the new true heading, against
    the measured ``forward`` and ``turn``.

    - ``lateral_turn`` [1/rad]: least-squares slope of the sideways displacement on
      ``forward * turn`` (an arc's chord lies ``forward * turn / 2`` sideways of the new
      heading; more is skid), and ``lateral_slip`` [-]: the RMS of what the slope leaves,
      per metre travelled (the rest of the sideways slip);
    - ``forward_rel`` [-]: RMS of the forward residual per metre travelled, and
      ``forward_bias`` [-]: its mean per metre (the wheels' scale error);
    - ``forward_bias_rms`` [-] and ``forward_bias_max`` [-]: the RMS and the largest magnitude
      over the episodes of each episode's own ``forward_bias`` (the per-episode scale error: a
      wheel-radius draw and the slip of one run, which no white per-step noise describes);
    - ``turn_std`` [rad]: std of the turn residual per step (the gyro's error)."""
    lat, along, fwd, turn, dturn, ep_bias = [], [], [], [], [], []
    for ep in episodes:
        poses = np.vstack([ep["start"][None, :], ep["true"]])
        d = np.diff(poses[:, :2], axis=0)
        c, s = np.cos(poses[1:, 2]), np.sin(poses[1:, 2])
        lat.append(-s * d[:, 0] + c * d[:, 1])
        along.append(c * d[:, 0] + s * d[:, 1])
        fwd.append(ep["forward"])
        turn.append(ep["turn"])
        dturn.append(wrap_angle(np.diff(poses[:, 2])) - ep["turn"])
        travel = float(np.abs(ep["forward"]).sum())
        if travel > 0.0:
            ep_bias.append(float((along[-1] - ep["forward"]).sum()) / travel)
    lat, along, fwd, turn, dturn = map(np.concatenate, (lat, along, fwd, turn, dturn))
    ft = fwd * turn
    slope = float(ft @ lat / (ft @ ft)) if ft @ ft > 0 else math.nan
    per_m = float(fwd @ fwd)
    rest = lat - slope * ft
    res = along - fwd
    return {
        "lateral_turn": slope,
        "lateral_slip": math.sqrt(float(rest @ rest) / per_m) if per_m > 0 else math.nan,
        "forward_rel": math.sqrt(float(res @ res) / per_m) if per_m > 0 else math.nan,
        "forward_bias": float(res.sum() / np.abs(fwd).sum()) if per_m > 0 else math.nan,
        "forward_bias_rms": rmse(np.array(ep_bias)),
        "forward_bias_max": float(np.max(np.abs(ep_bias))) if ep_bias else math.nan,
        "turn_std": float(np.std(dturn)),
    }


def summarise(episodes: Sequence[Mapping[str, Any]], dt: float) -> dict[str, Any]:
    """The module docstring's figures over ``episodes`` (control period ``dt`` [s])."""
    errs, deltas, covs, heads, scans, losses, steps = [], [], [], [], [], 0, 0
    per_episode = []
    for ep in episodes:
        e = position_errors(ep["true"][:, :2], ep["est"][:, :2])
        errs.append(e)
        deltas.append(ep["est"][:, :2] - ep["true"][:, :2])
        covs.append(ep["cov"][:, :2, :2])
        per_episode.append({"track": ep.get("track"), "seed": ep.get("seed"), "steps": e.size,
                            "rmse": rmse(e), "coverage": coverage(deltas[-1], covs[-1]),
                            "success": bool(ep["success"])})  # fmt: skip
        heads.append(wrap_angle(ep["est"][:, 2] - ep["true"][:, 2]))
        scans.append(np.asarray(ep.get("scan", np.zeros(e.size, bool)), bool))
        losses += loss_events(e)
        steps += e.size
    err = np.concatenate(errs)
    delta, cov, scan = np.concatenate(deltas), np.concatenate(covs), np.concatenate(scans)
    major = np.sqrt(np.linalg.eigvalsh(cov)[:, -1]) if cov.size else np.zeros(0)
    hours = steps * dt / 3600.0
    return {
        "rmse": rmse(err),
        "p99": float(np.percentile(err, 99)),
        "losses_per_h": losses / hours if hours > 0 else math.nan,
        "coverage": coverage(delta, cov),
        "coverage_scan": coverage(delta[scan], cov[scan]),
        "sd_ratio": float(np.median(major)) / rmse(err) if err.size and rmse(err) > 0 else math.nan,
        "heading_rmse": rmse(np.concatenate(heads)),
        "success": float(np.mean([ep["success"] for ep in episodes])),
        "cross_track_rms": rmse(np.concatenate([ep["cross_track"] for ep in episodes])),
        "person_collisions": float(np.mean([ep.get("person", False) for ep in episodes])),
        "episodes": len(episodes),
        "hours": hours,
        "per_episode": per_episode,  # each episode's own RMSE [m] and coverage [-]
    }


def measure(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    specs: Sequence[str],
    seeds: Sequence[int],
    tracks: Sequence[str],
    realism: str | None = None,
    log: Any = print,
    controller: str = "pid",
    motion: bool = False,
) -> list[dict[str, Any]]:
    """Rows (one per localiser spec) of :func:`summarise` over ``tracks`` x ``seeds``; with
    ``motion`` also ``row["motion"]``, :func:`motion_residuals` of the same episodes."""
    base = dict(env_kwargs)
    vehicle = base.get("vehicle", gym.spec(env_id).kwargs.get("vehicle", "differential"))
    vehicle = vehicle.get("kind", "differential") if isinstance(vehicle, Mapping) else vehicle
    if realism:
        base["sensors"] = deep_merge(SENSOR_REALISM[realism], base.get("sensors", {}))
    rows = []
    for spec in specs:
        t0 = time.perf_counter()
        kwargs = {**base, "localiser": deep_merge(localiser_config(spec, realism, vehicle),
                                                 base.get("localiser", {}))}  # fmt: skip
        episodes = []
        for track in tracks:
            for seed in seeds:
                ep = run_episode(env_id, {**kwargs, "track": track}, seed, controller)
                episodes.append({**ep, "track": track, "seed": seed})
        dt = float(np.median(np.diff(episodes[0]["t"]))) if episodes[0]["t"].size > 1 else 0.05
        row = {"localiser": spec, **summarise(episodes, dt)}
        if motion:
            row["motion"] = motion_residuals(episodes)
        row["wall_s"] = time.perf_counter() - t0
        log(f"{spec}: " + str({k: v for k, v in row.items() if k != "per_episode"}))
        rows.append(row)
    return rows


def table(rows: Sequence[Mapping[str, Any]]) -> str:
    head = ("| localiser | RMSE [m] | p99 [m] | losses / h | 95 % coverage | coverage, scan steps "
            "| median sd / RMSE | heading RMSE [deg] | cross-track RMS [m] | success | person hit "
            "| episodes |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")  # fmt: skip
    lines = [head]
    for r in rows:
        lines.append(
            f"| {r['localiser']} | {r['rmse']:.3f} | {r['p99']:.3f} | {r['losses_per_h']:.1f} "
            f"| {r['coverage']:.3f} | {r['coverage_scan']:.3f} | {r['sd_ratio']:.2f} "
            f"| {math.degrees(r['heading_rmse']):.2f} "
            f"| {r['cross_track_rms']:.3f} | {r['success']:.2f} "
            f"| {r['person_collisions']:.2f} | {r['episodes']} |"
        )
    return "\n".join(lines)


def per_episode_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Each episode of each row: its track, seed, steps, RMSE [m], coverage and success."""
    lines = ["| localiser | track | seed | steps | RMSE [m] | 95 % coverage | success |",
             "|---|---|---:|---:|---:|---:|---|"]  # fmt: skip
    for r in rows:
        for e in r["per_episode"]:
            lines.append(f"| {r['localiser']} | {e['track']} | {e['seed']} | {e['steps']} "
                         f"| {e['rmse']:.3f} | {e['coverage']:.3f} | {e['success']} |")  # fmt: skip
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--env-id", default="mobrob_gym/PathFollow-v0")
    ap.add_argument("--env-kwargs", default="{}", help="JSON mapping of gym.make kwargs")
    ap.add_argument("--realism", default=None, choices=sorted(LOCALISER_REALISM))
    ap.add_argument("--localisers", nargs="+", default=["mcl", "mcl:nocompass", "ekf", "odometry"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--tracks", nargs="+", default=["figure_eight", "slalom", "hairpin"])
    ap.add_argument("--controller", default="pid", help="the follower (baselines.make_controller)")
    ap.add_argument("--motion", action="store_true",
                    help="also print how the true motion differs from the odometry's")  # fmt: skip
    ap.add_argument("--per-episode", action="store_true",
                    help="also print each episode's RMSE and coverage (the pooled figure's "
                    "spread: a few biased episodes move it)")  # fmt: skip
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args(argv)
    kwargs = json.loads(args.env_kwargs)
    rows = measure(args.env_id, kwargs, args.localisers, range(args.seeds), args.tracks,
                   args.realism, controller=args.controller, motion=args.motion)  # fmt: skip
    print(table(rows))
    if args.per_episode:
        print(per_episode_table(rows))
    for r in rows:
        if "motion" in r:
            print(f"{r['localiser']} motion residuals: "
                  + ", ".join(f"{k} {v:.4g}" for k, v in r["motion"].items()))  # fmt: skip
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "rows": rows}, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

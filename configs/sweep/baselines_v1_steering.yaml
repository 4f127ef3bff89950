# Tune the steering-behaviour follower (baselines/steering.py) per vehicle on the v1 world's validation tracks
# (prediction, seek point, gains, speed law). One Ray Tune experiment per vehicle, 8 trials each, run one at a time (the same
# budget for every baseline: see baselines_v1_*.yaml); a trial evaluates the follower on
# configs/benchmark/validation.yaml (2 tracks x 3 seeds, MCL) and reports after each track
# (ASHA drops a setting that is poor after the first). With 8 trials Optuna's TPE is still in
# its random start-up phase (10 trials), so this is a seeded random search. Writes
# sweeps/baselines_v1_steering/best_<vehicle>.yaml: configs/baselines/<vehicle>.yaml with the best section.
# Run: nice -n 10 mobrob sweep --config configs/sweep/baselines_v1_steering.yaml --ray-cpus 1
# (scripts/tune_baselines_v1.sh runs them all; results in docs/baselines_results.md).
name: baselines_v1_steering
kind: baseline
controller: steering
vehicles: [differential, tricycle_front, tricycle_rear, ackermann]
env_id: mobrob_gym/PathFollow-v1
suite: configs/benchmark/validation.yaml
space:
  prediction_time: {uniform: [0.3, 1.2]}     # [s]
  radius: {uniform: [0.02, 0.2]}             # [m]
  seek_ahead: {uniform: [0.1, 0.8]}          # [m]
  seek_gain: {loguniform: [1.0, 6.0]}        # [1/s]
  cruise_speed: {uniform: [0.3, 1.0]}        # [m/s] (capped by the vehicle's max_speed)
  regulated_min_radius: {uniform: [0.5, 2.0]} # [m] speed scales down below this radius
search: {algorithm: optuna, num_samples: 8, seed: 0, max_concurrent: 1, start_from: untuned}
scheduler: {kind: asha, grace_period: 1, reduction_factor: 2, max_t: 2}
resources: {cpu: 1}
score: {success_rate: 1.0, cross_track_rms: -0.1}

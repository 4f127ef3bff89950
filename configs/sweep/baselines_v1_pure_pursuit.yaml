# Tune the pure pursuit follower (baselines/pure_pursuit.py) per vehicle on the v1 world's validation tracks
# (look-ahead law and speed law). One Ray Tune experiment per vehicle, 8 trials each, run one at a time (the same
# budget for every baseline: see baselines_v1_*.yaml); a trial evaluates the follower on
# configs/benchmark/validation.yaml (2 tracks x 3 seeds, MCL) and reports after each track
# (ASHA drops a setting that is poor after the first). With 8 trials Optuna's TPE is still in
# its random start-up phase (10 trials), so this is a seeded random search. Writes
# sweeps/baselines_v1_pure_pursuit/best_<vehicle>.yaml: configs/baselines/<vehicle>.yaml with the best section.
# Run: nice -n 10 mobrob sweep --config configs/sweep/baselines_v1_pure_pursuit.yaml --ray-cpus 1
# (scripts/tune_baselines_v1.sh runs them all; results in docs/baselines_results.md).
name: baselines_v1_pure_pursuit
kind: baseline
controller: pure_pursuit
vehicles: [differential, tricycle_front, tricycle_rear, ackermann]
env_id: mobrob_gym/PathFollow-v1
suite: configs/benchmark/validation.yaml
space:
  lookahead_time: {uniform: [0.5, 2.0]}      # [s]
  min_lookahead: {uniform: [0.2, 0.6]}       # [m]
  max_lookahead: {uniform: [0.7, 1.8]}       # [m] (kept above min_lookahead's range)
  cruise_speed: {uniform: [0.3, 1.0]}        # [m/s] (capped by the vehicle's max_speed)
  regulated_min_radius: {uniform: [0.5, 2.0]} # [m] speed scales down below this radius
search: {algorithm: optuna, num_samples: 8, seed: 0, max_concurrent: 1, start_from: untuned}
scheduler: {kind: asha, grace_period: 1, reduction_factor: 2, max_t: 2}
resources: {cpu: 1}
score: {success_rate: 1.0, cross_track_rms: -0.1}

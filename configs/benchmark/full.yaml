# Every named track x every vehicle x every localiser, 5 seeds each, in the realistic v1 world
# (long: tens of minutes per agent on 2 cores). Baselines that do not apply to a vehicle
# (stop_turn_go needs to turn in place) skip those cells; the JSON lists them under
# skipped_cells. The same suite on the frozen ideal world (v0): full_v0.yaml.
name: full
env_id: mobrob_gym/PathFollow-v1
tracks: [line, square, circle, figure_eight, s_curve, zigzag, slalom, hairpin]
vehicles: [differential, tricycle_front, tricycle_rear, ackermann]
localisers: [oracle, odometry, ekf, mcl]
episodes: 5
base_seed: 20_000
max_episode_steps: null

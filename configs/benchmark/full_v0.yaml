# full.yaml on the frozen ideal world, mobrob_gym/PathFollow-v0 (the v0 results; the shipped
# v0 models): same tracks, vehicles, localisers and seeds.
name: full_v0
env_id: mobrob_gym/PathFollow-v0
tracks: [line, square, circle, figure_eight, s_curve, zigzag, slalom, hairpin]
vehicles: [differential, tricycle_front, tricycle_rear, ackermann]
localisers: [oracle, odometry, ekf, mcl]
episodes: 5
base_seed: 20_000
max_episode_steps: null

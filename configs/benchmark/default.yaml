# The default benchmark (`mobrob eval`, `mobrob compare` without --suite): differential drive
# under MCL on held-out named tracks (training uses random tracks and the training track mix
# only) in the realistic v1 world. Episode i of every cell is reset with seed base_seed + i,
# for every agent. `--env-id mobrob_gym/PathFollowAckermann-v1` runs it on another vehicle.
# The same suite on the frozen ideal world (the published v0 results): default_v0.yaml.
name: default
env_id: mobrob_gym/PathFollow-v1
tracks: [s_curve, figure_eight, hairpin, slalom]
vehicles: [differential]
localisers: [mcl]
episodes: 5
base_seed: 10_000
max_episode_steps: null          # the env's own (episode.time_limit, 50 s)

# Validation tracks for model selection while training (the PPO config's eval_suite): the
# training callback keeps the checkpoint that does best here (success rate, then cross-track
# RMS). Disjoint from the benchmark suites' tracks (default.yaml, full.yaml), which stay the
# test set, and from the training tracks (random). Smooth (radius >= 1 m), so every vehicle
# can follow them: a rounded square (14 m, closed, 1 m corners) and a 20 m open track of
# alternating 1.5 m bends.
name: validation
env_id: mobrob_gym/PathFollow-v1    # training and sweeps replace it by their own env id
tracks:
  - rounded_square
  - {waypoints: [[0, 0], [4, 0], [6, 3], [10, 3], [12, 0], [15, 0], [17, 2]], kind: arcs, radius: 1.5}
vehicles: [differential]            # replaced by the trained vehicle
localisers: [mcl]
episodes: 3
base_seed: 20_000
max_episode_steps: null

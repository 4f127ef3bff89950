# The smallest suite, on the default (v1) world: for the tests and a smoke run (seconds).
# tiny_v0.yaml: the same on v0, for models trained on v0 (configs/ppo/ppo_tiny.yaml).
name: tiny
env_id: mobrob_gym/PathFollow-v1
tracks: [s_curve]
vehicles: [differential]
localisers: [mcl]
episodes: 2
base_seed: 10_000
max_episode_steps: 60            # [steps]

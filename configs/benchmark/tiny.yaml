# The smallest suite: for the tests and a smoke run (seconds).
name: tiny
env_id: mobrob_gym/PathFollow-v0
tracks: [s_curve]
vehicles: [differential]
localisers: [mcl]
episodes: 2
base_seed: 10_000
max_episode_steps: 60            # [steps]

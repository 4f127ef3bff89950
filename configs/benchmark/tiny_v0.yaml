# tiny.yaml on the frozen ideal world, mobrob_gym/PathFollow-v0: evaluates the models trained
# on v0 (configs/ppo/ppo_tiny.yaml, the tests' tiny run; a v0 model's observation has no scan,
# so it cannot run on v1).
name: tiny_v0
env_id: mobrob_gym/PathFollow-v0
tracks: [s_curve]
vehicles: [differential]
localisers: [mcl]
episodes: 2
base_seed: 10_000
max_episode_steps: 60            # [steps]

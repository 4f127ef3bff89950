# default.yaml on the frozen ideal world, mobrob_gym/PathFollow-v0: the suite of the v0
# results (README's v0 tables; the shipped v0 models models/ppo_<vehicle>/model.zip):
#   mobrob compare --suite configs/benchmark/default_v0.yaml
# Same tracks, vehicles, localisers and seeds as default.yaml.
name: default_v0
env_id: mobrob_gym/PathFollow-v0
tracks: [s_curve, figure_eight, hairpin, slalom]
vehicles: [differential]
localisers: [mcl]
episodes: 5
base_seed: 10_000
max_episode_steps: null          # the env's own (episode.time_limit, 50 s)

# A few thousand steps on the frozen v0 world: the tests' tiny run and a quick smoke run (not
# for results; `make demo` trains its v1 twin, configs/ppo/ppo_tiny-v1.yaml). A genuine
# rl-baselines3-zoo file (python -m rl_zoo3.train --algo ppo --env mobrob_gym/PathFollow-v0
# --gym-packages mobrob_gym -conf configs/ppo/ppo_tiny.yaml); `mobrob train` reads the
# `mobrob:` section too, which the zoo skips.
mobrob_gym/PathFollow-v0:
  n_envs: 2
  n_timesteps: 1_024             # [steps]
  policy: MlpPolicy
  n_steps: 64                    # [steps]
  batch_size: 64
  n_epochs: 2
  learning_rate: 3.0e-4
  gamma: 0.99
  policy_kwargs: "dict(net_arch=[32, 32], activation_fn=nn.Tanh)"
  normalize: true
  env_kwargs:
    localiser: mcl
    track: random
    episode: {time_limit: 5.0}   # [s]: 100 steps at 20 Hz

mobrob:
  seed: 0
  eval_suite: configs/benchmark/tiny_v0.yaml
  eval_freq: 512                 # [steps]
  checkpoint_freq: 256           # [steps]
  keep_checkpoints: 3

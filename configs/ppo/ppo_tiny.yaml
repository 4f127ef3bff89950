# A few thousand steps: for the tests and a quick smoke run (not for results).
mobrob_gym/PathFollow-v0:
  n_envs: 2
  n_timesteps: 1_024             # [steps]
  policy: MlpPolicy
  n_steps: 64                    # [steps]
  batch_size: 64
  n_epochs: 2
  learning_rate: 3.0e-4
  gamma: 0.99
  policy_kwargs:
    net_arch: [32, 32]
    activation_fn: tanh
  normalize: true
  env_kwargs:
    localiser: mcl
    track: random
  max_episode_steps: 100         # [steps]
  eval_suite: configs/benchmark/tiny.yaml
  eval_freq: 512                 # [steps]
  checkpoint_freq: 256           # [steps]
  keep_checkpoints: 3
  seed: 0

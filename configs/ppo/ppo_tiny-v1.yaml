# A few thousand steps on the default (v1) world: `make demo`'s training and a quick smoke run
# (not for results; the v1 models come from configs/ppo/ppo_<vehicle>-v1.yaml). The same
# hyperparameters as configs/ppo/ppo_tiny.yaml (its v0 twin, the tests' tiny run), the v1
# configs' training track mix. A genuine rl-baselines3-zoo file (python -m rl_zoo3.train
# --algo ppo --env mobrob_gym/PathFollow-v1 --gym-packages mobrob_gym -conf
# configs/ppo/ppo_tiny-v1.yaml); `mobrob train` reads the `mobrob:` section too.
mobrob_gym/PathFollow-v1:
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
    episode: {time_limit: 5.0}   # [s]: 100 steps at 20 Hz
  env_wrapper:
    - agents.train_tracks.TrainingTrackMix:
        weights: {smooth: 1.0, tight: 1.0, corners: 1.0, figure_eight: 1.0}

mobrob:
  seed: 0
  eval_suite: configs/benchmark/tiny.yaml
  eval_freq: 512                 # [steps]
  checkpoint_freq: 256           # [steps]
  keep_checkpoints: 3

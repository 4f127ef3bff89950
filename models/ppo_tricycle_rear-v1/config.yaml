mobrob_gym/PathFollowTricycleRear-v1:
  n_envs: 8
  n_timesteps: 1000000
  policy: MlpPolicy
  n_steps: 256
  batch_size: 512
  n_epochs: 5
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-0.5)
  normalize: dict(norm_obs=True, norm_reward=True, clip_obs=10.0)
  env_kwargs:
    localiser: mcl
    episode:
      stall_time: 4.0
  env_wrapper:
  - agents.train_tracks.TrainingTrackMix:
      weights:
        smooth: 1.0
        tight: 1.0
        corners: 1.0
        figure_eight: 1.0
mobrob:
  seed: 1
  eval_suite: configs/benchmark/validation.yaml
  eval_freq: 50000
  eval_episodes: 8
  checkpoint_freq: 100000
  keep_checkpoints: 3
  vec_env: dummy
  safety_stop:
    forward_only: true
  select_by: success_xte

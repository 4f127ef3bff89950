# PPO from scratch for differential on the v1 world (PathFollow-v1, its default config: MCL, the
# realistic world): the shipped model until 2026-12-18 and the belief ablation's config
# (docs/agents_v1.md; the shipped model now starts from a cloned follower:
# ppo_differential-v1.yaml). A genuine rl-baselines3-zoo file, which
#   python -m rl_zoo3.train --algo ppo --env mobrob_gym/PathFollow-v1 --gym-packages mobrob_gym \
#     -conf configs/ppo/ppo_differential_scratch-v1.yaml
# trains as it is; `mobrob train` reads its `mobrob:` section too. The ablation:
#   python -m agents.belief_ablation --config configs/ppo/ppo_differential_scratch-v1.yaml \
#     --out reports/belief_ablation_differential     # seeds 0 1 2
# Hyperparameters as configs/ppo/ppo_default.yaml.
# Training tracks: the env's own random tracks replaced at every reset by the training track
# mix (agents/train_tracks.py: smooth, tight bends at the vehicle's turning limit, corners,
# self-crossing figure-eights of random asymmetric lobes); the best checkpoint is picked on
# the validation tracks (configs/benchmark/validation.yaml, on the bare env); the benchmark
# suites' tracks are the test set. Step budget: sized to <= 20 min on the 2-core machine
# (docs/agents_v1.md: measured steps/s).

mobrob_gym/PathFollow-v1:
  n_envs: 8
  n_timesteps: 400_000           # [steps]: ~7 min at ~1,000 steps/s (first success at ~350k)
  policy: MlpPolicy
  n_steps: 256                   # per env per rollout [steps] -> 2048 per update
  batch_size: 512
  n_epochs: 5
  learning_rate: lin_3.0e-4      # linear decay to 0
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-0.5)"
  normalize: "dict(norm_obs=True, norm_reward=True, clip_obs=10.0)"
  env_kwargs:
    localiser: mcl
  env_wrapper:
    - agents.train_tracks.TrainingTrackMix:
        weights: {smooth: 1.0, tight: 1.0, corners: 1.0, figure_eight: 1.0}

# mobrob train's own keys (the zoo skips this section).
mobrob:
  seed: 0                        # the zoo's is its --seed (default: random)
  vec_env: dummy
  eval_suite: configs/benchmark/validation.yaml  # model selection; the benchmark is the test
  eval_freq: 50_000              # [steps]
  eval_episodes: 2               # per validation cell
  checkpoint_freq: 100_000       # [steps]
  keep_checkpoints: 3
  # the followers' safety stop (baselines/safety.py, agents/safety_filter.py) on PPO's action,
  # in training and in every evaluation of the model (its .zip carries the switch), the
  # followers' defaults; forward_only: the speed action maps onto forward speeds, (a + 1) / 2
  # (with the stop but without it, 400k steps never succeeded on the validation tracks:
  # docs/agents_v1.md)
  safety_stop: {forward_only: true}
  # the belief ablation (agents/belief_ablation.py): uncomment to train the same policy with
  # the localiser's belief zeroed in its observation
  # zero_obs_fields: [loc_std, ess_fraction]

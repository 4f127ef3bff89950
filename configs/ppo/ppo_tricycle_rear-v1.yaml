# PPO for tricycle_rear on the v1 world (PathFollowTricycleRear-v1, its default config: MCL, the realistic world): a
# genuine rl-baselines3-zoo file, which
#   python -m rl_zoo3.train --algo ppo --env mobrob_gym/PathFollowTricycleRear-v1 --gym-packages mobrob_gym \
#     -conf configs/ppo/ppo_tricycle_rear-v1.yaml
# trains as it is; `mobrob train` reads its `mobrob:` section too (scripts/train_v1.sh has the
# committed command: output models/ppo_tricycle_rear-v1/). Hyperparameters as configs/ppo/ppo_default.yaml.
# Training tracks: the env's own random tracks replaced at every reset by the training track
# mix (agents/train_tracks.py: smooth, tight bends at the vehicle's turning limit, corners,
# self-crossing figure-eights of random asymmetric lobes); the best checkpoint is picked on
# the validation tracks (configs/benchmark/validation.yaml, on the bare env); the benchmark
# suites' tracks are the test set. Step budget: sized to <= 20 min on the 2-core machine
# (docs/agents_v1.md: measured steps/s).

mobrob_gym/PathFollowTricycleRear-v1:
  n_envs: 8
  n_timesteps: 1_000_000         # [steps]: ~12-17 min at ~1,000-1,400 steps/s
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
    # training only (the benchmark keeps v1's 10 s): a standstill or a rocking policy is
    # 'lost' after 4 s without 0.1 m of progress, so creeping costs its -20 sooner
    # (docs/agents_v1.md, "The tricycles")
    episode: {stall_time: 4.0}
  env_wrapper:
    - agents.train_tracks.TrainingTrackMix:
        weights: {smooth: 1.0, tight: 1.0, corners: 1.0, figure_eight: 1.0}

# mobrob train's own keys (the zoo skips this section).
mobrob:
  seed: 1                        # the zoo's is its --seed (default: random)
  vec_env: dummy
  eval_suite: configs/benchmark/validation.yaml  # model selection; the benchmark is the test
  eval_freq: 50_000              # [steps]
  # per validation cell: 2 tracks x 8 = 16 episodes an evaluation (2, i.e. 4 episodes, before
  # 2026-12-18: they could not tell a checkpoint that meets one person in 20 from one that
  # meets none; the steered vehicles' configs validate on 16 too). Rule stated before the
  # runs with it (2026-12-18 10:05 UTC): seeds 0 and 1 retrained with this config, the one
  # whose best checkpoint scores higher by select_by (success, then XTE) ships. That morning
  # seed 0 did (850k: 1.000, 0.036 m; seed 1's best 350k: 1.000, 0.040 m); on the world of
  # that afternoon (the re-spread after a loss, the 0.2-m stop margin) seed 1 does (1.0M:
  # 1.000, 0.035 m; seed 0's best 550k: 1.000, 0.038 m; docs/agents_v1.md)
  eval_episodes: 8
  checkpoint_freq: 100_000       # [steps]
  keep_checkpoints: 3
  # the followers' safety stop (baselines/safety.py, agents/safety_filter.py) on PPO's action,
  # in training and in every evaluation of the model (its .zip carries the switch), the
  # followers' defaults; forward_only: the speed action maps onto forward speeds, (a + 1) / 2,
  # so a new policy starts at half speed and cannot learn to rock about a standstill (250k
  # steps, rear tricycle: validation success 0.5 and training success 0.76 with it, 0 and
  # 0.00-0.03 without; docs/agents_v1.md)
  safety_stop: {forward_only: true}
  # the belief ablation (agents/belief_ablation.py): uncomment to train the same policy with
  # the localiser's belief zeroed in its observation
  # zero_obs_fields: [loc_std, ess_fraction]

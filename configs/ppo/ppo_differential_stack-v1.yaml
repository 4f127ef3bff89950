# The belief ablation with memory: configs/ppo/ppo_differential_scratch-v1.yaml (the
# memoryless ablation's config) with `frame_stack: 4` and nothing else changed. The policy sees
# its last 4 observations (VecFrameStack under VecNormalize; the model carries the stacking
# into every evaluation, agents/policies.py FrameStackPolicy), and the ablation zeroes
# loc_std and ess_fraction in each of them.
# Why 4: at the 20 Hz control rate (control_dt 0.05 s) 4 observations span 0.2 s, about one
# period of the v1 scanner (scan_rate 5.5 Hz, mobrob_gym/sensors/realism.py: 0.18 s), the scan MCL
# weighs its particles with. A stack of 4 thus shows how the belief moved across about one
# correction (and the speed and yaw rate that moved it), which one observation cannot; more
# frames widen the first layer (48 -> 192 inputs) for history the belief itself summarises.
# The ablation:
#   python -m agents.belief_ablation --config configs/ppo/ppo_differential_stack-v1.yaml \
#     --out reports/belief_ablation_differential_stack     # seeds 0 1 2
# (or scripts/belief_ablation_v1.sh differential --config configs/ppo/ppo_differential_stack-v1.yaml
#  --out reports/belief_ablation_differential_stack)

mobrob_gym/PathFollow-v1:
  n_envs: 8
  n_timesteps: 400_000           # [steps]: ~7 min at ~1,000 steps/s (first success at ~350k)
  policy: MlpPolicy
  frame_stack: 4                 # the last 4 observations [-] (0.2 s at 20 Hz; above)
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

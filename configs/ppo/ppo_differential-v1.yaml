# PPO for the differential robot on the v1 world (PathFollow-v1, its default config), started
# by behaviour cloning from the tuned pure_pursuit follower (agents/bc_init.py); the shipped
# model models/ppo_differential-v1/ (scripts/train_v1.sh differential). The same
# hyperparameters, track mix, safety stop and forward speeds as ppo_differential_scratch-v1.yaml
# (PPO from scratch, 400k steps: the belief ablation's config). The teacher picked on the
# validation tracks (16 MCL episodes: pure_pursuit, pid, stanley, stop_turn_go all 1.00
# success and no collision; pure_pursuit the highest return, 110.4). Trains with
#   mobrob train --config configs/ppo/ppo_differential-v1.yaml --runs-dir models --name ppo_differential-v1
# (docs/agents_v1.md, "PPO from a cloned follower").

mobrob_gym/PathFollow-v1:
  n_envs: 8
  n_timesteps: 200_000           # [steps] of PPO, after the 40k cloning steps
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
  callback:
    - agents.bc_init.BehaviourCloningInit:
        teacher: pure_pursuit    # tuned for the vehicle (configs/baselines/differential.yaml)
        steps: 40_000            # [steps] teacher-driven, all envs together
        noise: 0.3               # [-] std of the noise on the executed action
        epochs: 20

# mobrob train's own keys (the zoo skips this section).
mobrob:
  # the zoo's is its --seed (default: random). Seed 0: of the two training seeds run with
  # this config (0 and 1, every vehicle alike), the one whose best checkpoint scores higher by
  # select_by (success, then cross-track RMS) on its 4 validation episodes, a rule stated
  # before the runs. On the world of 2026-12-18 afternoon (the re-spread after a loss, the
  # 0.2-m stop margin): seed 0 1.000 / 0.026 m at 25k, seed 1 1.000 / 0.030 m at 125k (the
  # morning's world: seed 1 shipped, 1.000 / 0.024 m at 50k; docs/agents_v1.md)
  seed: 0
  vec_env: dummy
  eval_suite: configs/benchmark/validation.yaml  # model selection; the benchmark is the test
  eval_freq: 25_000              # [steps]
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

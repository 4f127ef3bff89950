# PPO for tricycle_front on the v1 world (PathFollowTricycleFront-v1, its default config: MCL, the realistic world): a
# genuine rl-baselines3-zoo file, which
#   python -m rl_zoo3.train --algo ppo --env mobrob_gym/PathFollowTricycleFront-v1 --gym-packages mobrob_gym \
#     -conf configs/ppo/ppo_tricycle_front-v1.yaml
# trains as it is; `mobrob train` reads its `mobrob:` section too (scripts/train_v1.sh has the
# committed command: output models/ppo_tricycle_front-v1/). Hyperparameters as configs/ppo/ppo_default.yaml.
# Training tracks: the env's own random tracks replaced at every reset by the training track
# mix (agents/train_tracks.py: smooth, tight bends at the vehicle's turning limit, corners,
# self-crossing figure-eights of random asymmetric lobes); the best checkpoint is picked on
# the validation tracks (configs/benchmark/validation.yaml, on the bare env); the benchmark
# suites' tracks are the test set. Step budget: sized to <= 20 min on the 2-core machine
# (docs/agents_v1.md: measured steps/s).
# Start: behaviour cloning from the tuned stanley follower (agents/bc_init.py; the teacher
# picked on the validation tracks, 16 MCL episodes: stanley 1.00 success, 0 collisions;
# pid 0.94, pure_pursuit 0.88), then PPO with the followers' safety stop, forward speeds only.

mobrob_gym/PathFollowTricycleFront-v1:
  n_envs: 8
  n_timesteps: 200_000           # [steps] of PPO, after the 40k cloning steps (docs/agents_v1.md)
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
  # before the first rollout: fit the policy (mean, value, log_std) to the teacher driving
  # the training envs with noise on its actions (agents/bc_init.py)
  callback:
    - agents.bc_init.BehaviourCloningInit:
        teacher: stanley         # tuned for the vehicle (configs/baselines/tricycle_front.yaml)
        steps: 40_000            # [steps] teacher-driven, all envs together
        noise: 0.3               # [-] std of the noise on the executed action
        epochs: 20

# mobrob train's own keys (the zoo skips this section).
mobrob:
  # the zoo's is its --seed (default: random). Seed 1: of the two training seeds run with this
  # config (0 and 1), the one whose best checkpoint scores higher by select_by on the 16
  # validation episodes, a rule stated before the runs: on the world of 2026-12-18 afternoon
  # (the re-spread after a loss, the 0.2-m stop margin) seed 1's 175k 1.000 / 114.5 against
  # seed 0's 175k 1.000 / 111.7 (that morning: 100k 1.000 / 106.6 against 175k 1.000 / 106.2;
  # before the people fix: 75k 1.000 / 104.5 against 125k 1.000 / 93.6; docs/agents_v1.md)
  seed: 1
  vec_env: dummy
  eval_suite: configs/benchmark/validation.yaml  # model selection; the benchmark is the test
  eval_freq: 25_000              # [steps]
  # Model selection, fixed before the run that uses it was trained (2026-12-18): the best
  # checkpoint is the one with the highest validation success, ties broken by the higher mean
  # return (select_by: success_return; the default, success_xte, broke them by the lower
  # cross-track RMS and kept the slow 25k checkpoint close to the teacher), over 8 episodes
  # per validation cell: 2 tracks x 8 = 16 episodes an evaluation (4 before, which could not
  # separate the checkpoints). The validation suite only; never the benchmark. The PPO budget
  # stays 200_000 steps, the teacher as before.
  eval_episodes: 8               # per validation cell
  select_by: success_return
  checkpoint_freq: 100_000       # [steps]
  keep_checkpoints: 3
  # the followers' safety stop (baselines/safety.py, agents/safety_filter.py) on PPO's action,
  # in training and in every evaluation of the model (its .zip carries the switch), the
  # followers' defaults; forward_only: the speed action maps onto forward speeds, (a + 1) / 2
  # (docs/agents_v1.md)
  safety_stop: {forward_only: true}
  # the belief ablation (agents/belief_ablation.py): uncomment to train the same policy with
  # the localiser's belief zeroed in its observation
  # zero_obs_fields: [loc_std, ess_fraction]

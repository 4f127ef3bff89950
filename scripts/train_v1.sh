#!/usr/bin/env bash
# Train the shipped v1 PPO models: one committed command per vehicle, each on its v1 id's
# default config (configs/ppo/ppo_<vehicle>-v1.yaml: MCL, the realistic world, the training
# track mix; the best checkpoint picked on the validation tracks), into
# models/ppo_<vehicle>-v1/ (model.zip, best_model.zip, vecnormalize.pkl, config.yaml,
# progress.csv, episodes.csv, evaluations.csv). Sized to <= 20 min each on the 2-core machine
# when it is not shared (docs/agents_v1.md). PPO runs with the followers' safety stop
# (mobrob.safety_stop in the configs); the Ackermann and front-tricycle runs start from a
# behaviour-cloned follower (agents/bc_init.py: 40k teacher steps before the n_timesteps of
# PPO). Run one at a time; --overwrite replaces a model
# folder that is already there:
#   scripts/train_v1.sh                  # all four, one after the other
#   scripts/train_v1.sh ackermann        # one vehicle
#   scripts/train_v1.sh tricycle_rear --overwrite   # retrain a shipped model
#   scripts/train_v1.sh differential --n-timesteps 4096 --runs-dir /tmp/smoke   # a smoke run
# (the arguments after the vehicle go to `mobrob train` and override the ones here).
set -euo pipefail
cd "$(dirname "$0")/.."
MOBROB=${MOBROB:-mobrob}
vehicles=(differential tricycle_front tricycle_rear ackermann)
if [[ $# -gt 0 && $1 != -* ]]; then
  vehicles=("$1")
  shift
fi
for v in "${vehicles[@]}"; do
  echo "== ppo_${v}-v1 $(date -u +%H:%M:%S)"
  # the commands, one per vehicle:
  #   mobrob train --config configs/ppo/ppo_differential-v1.yaml --runs-dir models --name ppo_differential-v1 [--overwrite]
  #   mobrob train --config configs/ppo/ppo_tricycle_front-v1.yaml --runs-dir models --name ppo_tricycle_front-v1
  #   mobrob train --config configs/ppo/ppo_tricycle_rear-v1.yaml --runs-dir models --name ppo_tricycle_rear-v1
  #   mobrob train --config configs/ppo/ppo_ackermann-v1.yaml --runs-dir models --name ppo_ackermann-v1
  $MOBROB train --config "configs/ppo/ppo_${v}-v1.yaml" --runs-dir models --name "ppo_${v}-v1" \
    --no-progress-bar "$@"
done
echo "== done $(date -u +%H:%M:%S)"

#!/usr/bin/env bash
# The v1 leaderboard: per vehicle, every baseline tuned and untuned (pid, pid:untuned, ...)
# and the vehicle's v1 PPO model, on the held-out benchmark tracks
# (configs/benchmark/default.yaml) on its v1 id, under the oracle and MCL localisers: the
# leaderboard's "Success (oracle)", "XTE (mcl)", ... columns say what localisation costs each
# agent. Writes reports/v1_<vehicle>/ (LEADERBOARD.md, leaderboard.json, plots) and
# TARGETS.md (python -m agents.targets: issue #15's targets under MCL).
#   scripts/leaderboard_v1.sh               # all four vehicles
#   scripts/leaderboard_v1.sh ackermann --episodes 2 --no-video
set -euo pipefail
cd "$(dirname "$0")/.."
MOBROB=${MOBROB:-mobrob}
PY=${PYTHON:-python}
declare -A ids=([differential]=PathFollow [tricycle_front]=PathFollowTricycleFront
                [tricycle_rear]=PathFollowTricycleRear [ackermann]=PathFollowAckermann)
vehicles=(differential tricycle_front tricycle_rear ackermann)
if [[ $# -gt 0 && $1 != -* ]]; then
  vehicles=("$1")
  shift
fi
for v in "${vehicles[@]}"; do
  env_id="mobrob_gym/${ids[$v]}-v1"
  # the baselines that can drive this vehicle (stop_turn_go: the differential only)
  mapfile -t agents < <("$PY" -c "from agents.cli import applicable_baselines
print('\n'.join(applicable_baselines(['$v'])))")
  model="models/ppo_${v}-v1"
  [[ -f "$model/model.zip" ]] && agents+=("$model") || echo "($model not trained yet: baselines only)"
  $MOBROB compare --suite configs/benchmark/default.yaml --env-id "$env_id" \
    --localiser oracle mcl --agents "${agents[@]}" --name "v1_${v}" "$@"
  # issue #15's targets under MCL alone (the leaderboard's headline pools both localisers)
  [[ -f "$model/model.zip" ]] && "$PY" -m agents.targets "reports/v1_${v}" | tee "reports/v1_${v}/TARGETS.md"
done

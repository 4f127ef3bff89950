#!/usr/bin/env bash
# The belief ablation on v1 (agents/belief_ablation.py): per vehicle and training seed, the
# full PPO model and the same config with loc_std and ess_fraction zeroed in the policy's
# observation (mobrob.zero_obs_fields), both evaluated on the held-out benchmark tracks under
# MCL, and the full one under the oracle; mean, std over seeds and the paired effect size in
# reports/belief_ablation_<vehicle>/summary.md. 3 seeds x 2 trainings of ~17 min each: about
# 1 h 45 min per vehicle on the 2-core machine.
#   scripts/belief_ablation_v1.sh ackermann                     # seeds 0 1 2
#   scripts/belief_ablation_v1.sh differential --config configs/ppo/ppo_differential_scratch-v1.yaml
#       # PPO from scratch: the study of 2026-12-18 (docs/agents_v1.md); a later --config wins
#   scripts/belief_ablation_v1.sh ackermann --seeds 0 1 2 3 4
#   scripts/belief_ablation_v1.sh differential --n-timesteps 4096 --episodes 1 --out /tmp/x  # smoke
# One process per seed (resumable: trained runs and their evaluations are kept), then collect:
#   for s in 0 1 2; do scripts/belief_ablation_v1.sh differential --seeds $s & done; wait
#   scripts/belief_ablation_v1.sh differential                  # only collects
# With memory (frame_stack: 4, the belief zeroed in every frame; docs/agents_v1.md), two
# processes, the full and the zeroed model of each seed side by side, then collect:
#   c=(--config configs/ppo/ppo_differential_stack-v1.yaml --out reports/belief_ablation_differential_stack)
#   for v in full ablated; do scripts/belief_ablation_v1.sh differential "${c[@]}" --variants $v & done; wait
#   scripts/belief_ablation_v1.sh differential "${c[@]}"       # only collects
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
v=${1:?usage: scripts/belief_ablation_v1.sh VEHICLE [options of python -m agents.belief_ablation]}
shift
nice -n 10 "$PY" -m agents.belief_ablation --config "configs/ppo/ppo_${v}-v1.yaml" \
  --suite configs/benchmark/default.yaml --out "reports/belief_ablation_${v}" "$@"

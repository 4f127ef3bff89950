#!/usr/bin/env bash
# Tune every classical baseline that has parameters, per vehicle, on the v1 world's validation
# tracks (configs/sweep/baselines_v1_*.yaml: 8 trials per baseline per vehicle, one trial at a
# time on a local one-CPU Ray). Each sweep writes sweeps/baselines_v1_<controller>/ (trials.csv,
# best_<vehicle>.yaml); copy the best sections into configs/baselines/<vehicle>.yaml (the
# hand-set ones stay in configs/baselines/untuned/). Results: docs/baselines_results.md.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
for controller in pid pure_pursuit stanley steering stop_turn_go; do
  echo "== $controller $(date -u +%H:%M:%S)"
  nice -n 10 "$PY" -m agents.cli sweep --config "configs/sweep/baselines_v1_${controller}.yaml" \
    --ray-cpus 1 --overwrite "$@"
done
echo "== done $(date -u +%H:%M:%S)"

#!/usr/bin/env bash
# Make the v1 chain again after a change of the v1 world (every v1 episode it touches changes,
# so the tuned baselines, the shipped PPO models and the leaderboards go stale together):
#   1. tune the baselines (scripts/tune_baselines_v1.sh, ~8 min on one core) and collect them
#      into configs/baselines/<vehicle>.yaml (scripts/collect_tuned_baselines.py);
#   2. train every configs/ppo/ppo_<vehicle>-v1.yaml with seeds 0 and 1, two trainings at a
#      time (~35 min on the 2-core machine: the rear tricycle's 1M steps take ~15 min each);
#   3. ship the better seed of each vehicle (python -m agents.seed_pick --ship: the config's
#      select_by on the validation episodes, a tie to seed 0; sets mobrob.seed);
#   4. the four leaderboards (scripts/leaderboard_v1.sh <vehicle> --no-video), two at a time,
#      with TARGETS.md (python -m agents.targets).
# Then update the seeds' comments in the configs and the docs (docs/agents_v1.md,
# docs/baselines_results.md, README) with the new numbers, and commit.
#   scripts/remake_v1.sh                      # all of it (~60 min)
#   scripts/remake_v1.sh --skip-tune          # the baselines' tuning kept
#   scripts/remake_v1.sh --runs-dir /tmp/r2   # where the trainings go (default /tmp/runs_v1)
#   scripts/remake_v1.sh --dry-run            # print the steps, run nothing
# Logs: <runs-dir>/logs/. A training that fails stops the chain before anything is shipped.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
MOBROB=${MOBROB:-mobrob}
runs=/tmp/runs_v1
tune=1
dry=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --runs-dir) runs=$2; shift 2 ;;
    --skip-tune) tune=0; shift ;;
    --dry-run) dry=1; shift ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "remake_v1.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
logs="$runs/logs"
run() {  # echo, then run unless --dry-run
  echo "+ $*"
  if [[ $dry == 0 ]]; then "$@"; fi
}
run_logged() {  # <log> <command>...: the same, its output into <log>
  local log=$1
  shift
  echo "+ $* > $log"
  if [[ $dry == 0 ]]; then "$@" > "$log" 2>&1; fi
}
stamp() { echo "== $1 $(date -u +%H:%M:%S)"; }
[[ $dry == 0 ]] && mkdir -p "$logs"

if [[ $tune == 1 ]]; then
  stamp "tune"
  run scripts/tune_baselines_v1.sh
  run "$PY" scripts/collect_tuned_baselines.py --commit "$(git rev-parse --short HEAD)"
fi

train_queue() {  # <vehicle:seed>... one after the other
  for vs in "$@"; do
    v=${vs%%:*}
    s=${vs##*:}
    run_logged "$logs/train_${v}_s${s}.log" "$MOBROB" train \
      --config "configs/ppo/ppo_${v}-v1.yaml" --runs-dir "$runs" --name "ppo_${v}-v1_s${s}" \
      --seed "$s" --no-progress-bar --overwrite
  done
}
stamp "train"
# balanced by length: each queue has one 1M-step rear-tricycle run and three cloned ones
train_queue tricycle_rear:0 differential:0 differential:1 tricycle_front:0 &
queue_a=$!
train_queue tricycle_rear:1 tricycle_front:1 ackermann:0 ackermann:1 &
queue_b=$!
wait "$queue_a" || { echo "a training failed: see $logs" >&2; exit 1; }
wait "$queue_b" || { echo "a training failed: see $logs" >&2; exit 1; }

stamp "ship"
for v in differential tricycle_front tricycle_rear ackermann; do
  run "$PY" -m agents.seed_pick --vehicle "$v" --runs-dir "$runs" --ship
done

stamp "leaderboards"
board() { for v in "$@"; do run_logged "$logs/board_${v}.log" scripts/leaderboard_v1.sh "$v" --no-video; done; }
board differential tricycle_front &
board_a=$!
board tricycle_rear ackermann &
board_b=$!
wait "$board_a" && wait "$board_b"
stamp "done"
[[ $dry == 1 ]] || cat reports/v1_*/TARGETS.md

#!/bin/bash
# Runs the cells of the paper's Table III with `fedec nav` and writes the report.
#
# A cell is KIND_WORLD_MODE: KIND wayfast (the MPC over the model's traversability) or badgr
# (the sampling planner over the model's collision probabilities); WORLD forest or parking;
# MODE local, central, fedavg, fedec (the models `fedec experiment` saved under
# DIR/models/<mode>/<robot>.blob, Central's as DIR/models/central/central.blob) or oracle
# (wayfast_*_oracle: the MPC over the world's true traversability; badgr_*_oracle: the
# sampling planner with a perfect collision predictor). Each cell writes OUT/CELL/r.json,
# its log and one PNG per trial; a cell whose r.json exists is skipped, so an interrupted
# run resumes where it stopped. The settings of every cell are the same (same starts and
# goals in every row): --trials, --seed, 15 m goals, 75 s per trial, a camera frame and a
# model prediction every 3 control steps, one thread.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tools/scripts/table3.sh --fedec BIN --out DIR [--wayfast-models DIR] [--badgr-models DIR]
                               [--cells "CELL ..."] [--trials N] [--seed S] [--max-trial-s S]
                               [--forest-robot ID] [--parking-robot ID]
  --fedec BIN            the fedec binary (build/tools/fedec/fedec)
  --out DIR              one sub-directory per cell, plus report.md and table3.json
  --wayfast-models DIR   a `fedec experiment --model wayfast-lite` output directory
  --badgr-models DIR     a `fedec experiment --model badgr-lite` output directory
  --cells "..."          the cells to run (default: every cell whose models are given,
                         plus the four oracle cells)
  --trials N             trials per cell (default 20)
  --seed S               the trials' seed: the same starts and goals in every cell (default 1)
  --max-trial-s S        time limit per trial (default 75)
  --forest-robot ID      whose models drive the forest cells (default robot-01)
  --parking-robot ID     whose models drive the parking cells (default robot-03)
EOF
}

fedec="" out="" wayfast="" badgr="" cells="" trials=20 seed=1 max_trial_s=75
forest_robot=robot-01 parking_robot=robot-03
while [ $# -gt 0 ]; do
  case "$1" in
    --fedec) fedec=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --wayfast-models) wayfast=$2; shift 2 ;;
    --badgr-models) badgr=$2; shift 2 ;;
    --cells) cells=$2; shift 2 ;;
    --trials) trials=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --max-trial-s) max_trial_s=$2; shift 2 ;;
    --forest-robot) forest_robot=$2; shift 2 ;;
    --parking-robot) parking_robot=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "table3.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$fedec" ] || { echo "table3.sh: --fedec '$fedec' is not an executable" >&2; exit 2; }
[ -n "$out" ] || { echo "table3.sh: --out is required" >&2; exit 2; }
for d in "$wayfast" "$badgr"; do
  [ -z "$d" ] || [ -d "$d/models" ] || { echo "table3.sh: '$d' has no models/ directory" >&2; exit 2; }
done

modes="local central fedavg fedec"
if [ -z "$cells" ]; then
  for world in forest parking; do
    cells="$cells wayfast_${world}_oracle badgr_${world}_oracle"
    for mode in $modes; do
      [ -z "$wayfast" ] || cells="$cells wayfast_${world}_${mode}"
      [ -z "$badgr" ] || cells="$cells badgr_${world}_${mode}"
    done
  done
fi

mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
common=(--trials "$trials" --seed "$seed" --predict-every 3 --goal-distance-m 15
        --max-trial-s "$max_trial_s" --threads 1)
for cell in $cells; do
  IFS=_ read -r kind world mode <<<"$cell"
  case "$kind/$world/$mode" in
    wayfast/forest/*|wayfast/parking/*|badgr/forest/*|badgr/parking/*) ;;
    *) echo "table3.sh: bad cell '$cell' (want wayfast|badgr _ forest|parking _ mode)" >&2; exit 2 ;;
  esac
  dir="$out/$cell"
  if [ -f "$dir/r.json" ]; then echo "$cell: done before, kept"; continue; fi
  robot=$forest_robot; [ "$world" = parking ] && robot=$parking_robot
  models=$wayfast; [ "$kind" = badgr ] && models=$badgr
  case "$mode" in
    oracle) source_flags=(--oracle); [ "$kind" = badgr ] && source_flags+=(--oracle-sampling) ;;
    central) source_flags=(--model "$models/models/central/central.blob") ;;
    local|fedavg|fedec) source_flags=(--model "$models/models/$mode/$robot.blob") ;;
    *) echo "table3.sh: bad mode '$mode' in cell '$cell'" >&2; exit 2 ;;
  esac
  if [ "$mode" != oracle ] && [ -z "$models" ]; then
    echo "table3.sh: cell '$cell' needs --${kind}-models" >&2; exit 2
  fi
  mkdir -p "$dir"
  echo "$cell: running ($(date -u +%H:%M:%S))"
  start_s=$(date +%s)
  if ! "$fedec" nav --world "$world" "${source_flags[@]}" "${common[@]}" --tag "$kind-$mode" \
         --json "$dir/r.json.tmp" --png-dir "$dir" >"$dir/log.txt" 2>&1; then
    echo "table3.sh: cell '$cell' failed; the end of $dir/log.txt:" >&2
    tail -5 "$dir/log.txt" >&2
    exit 1
  fi
  mv "$dir/r.json.tmp" "$dir/r.json"  # only a finished cell counts as done
  echo "$cell: $(tail -1 "$dir/log.txt") [$(( $(date +%s) - start_s )) s]"
done

/usr/bin/python3 "$here/table3_report.py" --cells "$out" --out "$out/report.md" \
    --json "$out/table3.json"
echo "report: $out/report.md"

#!/usr/bin/env bash
# Regenerates every committed result file of the experiment under docs/experiment/ (the
# tables of docs/experiment.md). Each stage writes its files with a provenance.json beside
# them and a "provenance" field in every JSON file it writes: the command, the commit, the
# date and the machine (CPU model, cores). The fleets are rendered under $work (not
# committed; `fedec synth` is deterministic for a seed).
#
#   tools/scripts/experiment_results.sh clustering   # eps rules x embedders on 15 fleets
#   tools/scripts/experiment_results.sh badgr        # Table I, badgr-lite, paper budget, 3 seeds
#   tools/scripts/experiment_results.sh summary      # mean +- std over the badgr runs
#   tools/scripts/experiment_results.sh wayfast      # wayfast-lite, paper budget, seed 1 (~3 h+)
#   tools/scripts/experiment_results.sh codecs       # codec loss costs for `fedec bench upload`
#   tools/scripts/experiment_results.sh lr           # the quick budget's lr, on validation fleet 99
#   tools/scripts/experiment_results.sh quick        # Table I at the quick budget, small fleets, 3 seeds
#   tools/scripts/experiment_results.sh all          # all of the above, in this order
#
# Environment: FEDEC_BIN (default build/tools/fedec/fedec), FEDEC_RESULTS_DIR (default
# docs/experiment), FEDEC_RESULTS_WORK (fleets and scratch, default out/experiment-work),
# FEDEC_THREADS (training threads, default 2), FEDEC_ONNX (a ResNet-18 ONNX file for the
# embedder comparison; default out/resnet18.onnx, skipped when absent),
# FEDEC_SEEDS (the Table I runs as FLEET:INIT pairs, default "1:1 2:2 3:3"),
# FEDEC_COMMIT (the commit the binary was built from, default HEAD, +dirty for local edits),
# FEDEC_EXP_ARGS (more `fedec experiment` flags for the Table I runs, default none: the
# server's own eps rule; each run's report compares it with the other rules and a hand-set
# eps), FEDEC_RESUME=1 (a Table I or wayfast run picks up the modes an interrupted run of
# the same commit finished, `fedec experiment --resume`; refused across commits),
# FEDEC_TABLE_DIR (the folder of the badgr and summary stages under FEDEC_RESULTS_DIR,
# default badgr-lite-silhouette: the server's default eps rule; badgr-lite holds the
# runs made with FEDEC_EXP_ARGS="--eps auto").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fedec="${FEDEC_BIN:-$root/build/tools/fedec/fedec}"
out="${FEDEC_RESULTS_DIR:-$root/docs/experiment}"
work="${FEDEC_RESULTS_WORK:-$root/out/experiment-work}"
threads="${FEDEC_THREADS:-2}"
onnx="${FEDEC_ONNX:-$root/tests/data/embed/resnet18_grid.onnx}"
seeds="${FEDEC_SEEDS:-1:1 2:2 3:3}"
exp_args="${FEDEC_EXP_ARGS-}"
table="${FEDEC_TABLE_DIR:-badgr-lite-silhouette}"
# The eps rules' fleets: the gap rule was designed on fleet seed 1 (the default fleet) and
# checked on 11-16; the silhouette rule was designed on 1 and 11-16 and checked on 21-26,
# fleets never looked at while designing it (experiment_tables.py labels them so).
# Fleets 2 and 3 (full size, Table I's) were not looked at while designing either rule.
design_seeds="1"
table_seeds="2 3"
eval_seeds="11 12 13 14 15 16 21 22 23 24 25 26"
mkdir -p "$out" "$work"

commit="${FEDEC_COMMIT:-$(git -C "$root" rev-parse HEAD)$(git -C "$root" diff --quiet HEAD -- . ':!docs' || echo '+dirty')}"
cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -n1)"
cores="$(nproc)"

# provenance DIR COMMAND...: DIR/provenance.json, and the field in every *.json of DIR.
provenance() {
  local dir="$1"; shift
  python3 - "$dir" "$commit" "$cpu" "$cores" "$*" <<'PY'
import datetime, json, os, sys
d, commit, cpu, cores, cmd = sys.argv[1:]
p = {"command": cmd, "commit": commit,
     "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
     "cpu": cpu, "cores": int(cores)}
for name in os.listdir(d):
    if name.endswith(".json") and name != "provenance.json":
        path = os.path.join(d, name)
        with open(path) as f:
            j = json.load(f)
        if isinstance(j, dict):
            j["provenance"] = p
            with open(path, "w") as f:
                json.dump(j, f, indent=2)
                f.write("\n")
with open(os.path.join(d, "provenance.json"), "w") as f:
    json.dump(p, f, indent=2)
    f.write("\n")
for name in os.listdir(d):
    if name.endswith(".md") or name.endswith(".txt"):
        with open(os.path.join(d, name), "a") as f:
            f.write("\n---\nProduced by `%s` at commit %s on %s (%s, %s cores).\n"
                    % (cmd, commit, p["date"], cpu, cores))
PY
}

fleet() {  # fleet SEED [SYNTH FLAGS...] -> the fleet folder (rendered once)
  local seed="$1"; shift
  local dir="$work/fleet-$seed${1:+-small}"
  if [ ! -f "$dir/fleet.json" ]; then
    "$fedec" synth --out "$dir" --seed "$seed" --threads "$threads" "$@" > /dev/null
  fi
  echo "$dir"
}

# The eps rule's check fleets: the default fleet's 9 + 2 robots in 3 environments, with
# 60-120 samples a robot instead of 450-1000 (a fifth of the rendering; each robot's mean
# embedding is then a noisier sample of its environment, which makes clustering harder).
small=(--samples-min 60 --samples-max 120)

stage_clustering() {
  local dir="$out/clustering"
  rm -rf "$dir"; mkdir -p "$dir"
  local embedders="imagestats"
  [ -f "$onnx" ] && embedders="imagestats onnx:$onnx"
  for s in $design_seeds $table_seeds $eval_seeds; do
    local f full=0
    [[ " $design_seeds $table_seeds " == *" $s "* ]] && full=1
    if [ "$full" = 1 ]; then f="$(fleet "$s")"; else f="$(fleet "$s" "${small[@]}")"; fi
    for e in $embedders; do
      local tag="${e%%:*}" fraction=1
      # ResNet-18 runs on the reported (Table I) fleets only: ~0.1 s a frame on this machine.
      [ "$tag" = onnx ] && [ "$full" = 0 ] && continue
      # ResNet-18 on every frame of a full fleet is ~13 TFLOP: its mean over the first
      # quarter of each robot's frames instead.
      [ "$tag" = onnx ] && fraction=0.25
      "$fedec" experiment --clustering-only --data "$f" --out "$work/clustering" \
        --embedder "$e" --data-fraction "$fraction" --json "$dir/seed-$s-$tag.json" > /dev/null
    done
  done
  provenance "$dir" "tools/scripts/experiment_results.sh clustering" \
    "(per fleet: fedec synth --seed S [${small[*]} for the small ones]; fedec experiment" \
    "--clustering-only --data FLEET --embedder E --json seed-S-E.json; S in $design_seeds" \
    "$table_seeds (full fleets) $eval_seeds (small); onnx on the full fleets only," \
    "--data-fraction 0.25)"
}

# run_table MODEL FLEET_SEED INIT_SEED DEST EXTRA...: one Table I run at the paper budget.
run_table() {
  local model="$1" fs="$2" is="$3" dest="$4"; shift 4
  local f; f="$(fleet "$fs")"
  rm -rf "$dest"; mkdir -p "$dest"
  local scratch="/dev/shm/fedec-exp-$$"
  [ -d /dev/shm ] || scratch="$work/scratch"
  local run_out="$work/run-$model-$fs-$is" resume=()
  if [ "${FEDEC_RESUME:-0}" = 1 ]; then
    # A result states one commit: checkpoints of another build are not mixed in.
    if [ -f "$run_out/commit" ] && [ "$(cat "$run_out/commit")" != "$commit" ]; then
      echo "experiment_results.sh: $run_out holds checkpoints of $(cat "$run_out/commit")," \
        "not of $commit: remove it or run without FEDEC_RESUME" >&2
      return 1
    fi
    mkdir -p "$run_out"; echo "$commit" > "$run_out/commit"; resume=(--resume)
  fi
  local cmd=("$fedec" experiment --budget paper --model "$model" --data "$f" --seed "$is"
             --extra-modes ifca,cfl --sweep-epochs "" --sweep-codecs "" --threads "$threads"
             --work-dir "$scratch" --out "$run_out" "${resume[@]}" "$@")
  "${cmd[@]}" --json "$dest/experiment.json" > "$dest/summary.txt" 2>> "$work/run-$model-$fs-$is.log"
  cp "$work/run-$model-$fs-$is/report.md" "$work/run-$model-$fs-$is"/*.png "$dest/"
  provenance "$dest" "fedec synth --seed $fs; fedec experiment --budget paper --model $model" \
    "--seed $is --extra-modes ifca,cfl --sweep-epochs '' --sweep-codecs '' --threads $threads $*"
}

stage_badgr() {
  for pair in $seeds; do
    # shellcheck disable=SC2086
    run_table badgr-lite "${pair%%:*}" "${pair##*:}" \
      "$out/$table/fleet-${pair%%:*}-init-${pair##*:}" $exp_args
  done
}

stage_summary() {
  local runs=()
  for pair in $seeds; do
    local j="$out/$table/fleet-${pair%%:*}-init-${pair##*:}/experiment.json"
    [ -f "$j" ] && runs+=("$j")
  done
  local list; list="$(IFS=,; echo "${runs[*]}")"
  rm -rf "$out/$table/summary"
  "$fedec" experiment summary --runs "$list" --out "$out/$table/summary" > /dev/null
  provenance "$out/$table/summary" "fedec experiment summary --runs $list"
}

stage_wayfast() {
  # shellcheck disable=SC2086
  run_table wayfast-lite 1 1 "$out/wayfast-lite/fleet-1-init-1" $exp_args
}

# The codecs' validation-loss cost (Fed-EC with each codec against fp32), which
# `fedec bench upload --val-loss-from` reads. A smaller budget than Table I (stated in the
# file): 10 rounds, E = 2, on fleet seed 1.
stage_codecs() {
  local dest="$out/codecs"
  local f; f="$(fleet 1)"
  rm -rf "$dest"; mkdir -p "$dest"
  "$fedec" experiment --model badgr-lite --data "$f" --rounds 10 --local-epochs 2 --codec fp32 \
    --sweep-epochs "" --sweep-codecs fp32,fp16,int8,topk,topk8@0.1 --threads "$threads" \
    --work-dir "/dev/shm/fedec-codecs-$$" --out "$work/codecs" --json "$dest/experiment.json" \
    > "$dest/summary.txt" 2> "$work/codecs.log"
  provenance "$dest" "fedec synth --seed 1; fedec experiment --model badgr-lite --rounds 10" \
    "--local-epochs 2 --codec fp32 --sweep-epochs '' --sweep-codecs fp32,fp16,int8,topk,topk8@0.1"
}

# The learning rate of the quick budget (QUICK below: the demo's comparison and the
# seeds table this machine could afford), picked on a validation fleet that is never
# reported (seed 99, small): the lr with the lowest mean over the four modes' final
# average validation loss. The paper budget keeps the reference's 1e-4.
quick=(--rounds 6 --local-epochs 2)
stage_lr() {
  local dest="$out/lr-sweep"
  local f; f="$(fleet 99 "${small[@]}")"
  rm -rf "$dest"; mkdir -p "$dest"
  for lr in 1e-4 3e-4 1e-3; do
    "$fedec" experiment --model badgr-lite --data "$f" "${quick[@]}" --learning-rate "$lr" \
      --sweep-epochs "" --sweep-codecs "" --threads "$threads" --work-dir "/dev/shm/fedec-lr-$$" \
      --out "$work/lr-$lr" --json "$dest/lr-$lr.json" > "$dest/lr-$lr.txt" 2> "$work/lr-$lr.log"
  done
  provenance "$dest" "fedec synth --seed 99 ${small[*]}; fedec experiment --model badgr-lite" \
    "${quick[*]} --learning-rate LR --sweep-epochs '' --sweep-codecs '' (LR in 1e-4 3e-4 1e-3)"
}

# Table I at the quick budget over the seeds, on small fleets (what a loaded 2-core
# machine affords; NOT the paper's budget): the quick budget, the lr the lr stage picked
# (FEDEC_QUICK_LR), every mode including IFCA and CFL.
stage_quick() {
  local lr="${FEDEC_QUICK_LR:-1e-3}"
  for pair in $seeds; do
    local fs="${pair%%:*}" is="${pair##*:}"
    local f; f="$(fleet "$fs" "${small[@]}")"
    local dest="$out/badgr-lite-quick/fleet-$fs-init-$is"
    rm -rf "$dest"; mkdir -p "$dest"
    # shellcheck disable=SC2086
    "$fedec" experiment --model badgr-lite --data "$f" --seed "$is" "${quick[@]}" \
      --learning-rate "$lr" --extra-modes ifca,cfl --sweep-epochs "" --sweep-codecs "" \
      --threads "$threads" --work-dir "/dev/shm/fedec-quick-$$" --out "$work/quick-$fs-$is" \
      $exp_args --json "$dest/experiment.json" > "$dest/summary.txt" 2> "$work/quick-$fs-$is.log"
    cp "$work/quick-$fs-$is/report.md" "$work/quick-$fs-$is"/*.png "$dest/"
    provenance "$dest" "fedec synth --seed $fs ${small[*]}; fedec experiment --model badgr-lite" \
      "--seed $is ${quick[*]} --learning-rate $lr --extra-modes ifca,cfl --sweep-epochs ''" \
      "--sweep-codecs '' $exp_args"
  done
  local runs=()
  for pair in $seeds; do
    runs+=("$out/badgr-lite-quick/fleet-${pair%%:*}-init-${pair##*:}/experiment.json")
  done
  local list; list="$(IFS=,; echo "${runs[*]}")"
  rm -rf "$out/badgr-lite-quick/summary"
  "$fedec" experiment summary --runs "$list" --out "$out/badgr-lite-quick/summary" > /dev/null
  provenance "$out/badgr-lite-quick/summary" "fedec experiment summary --runs $list"
}

case "${1:-all}" in
  clustering) stage_clustering ;;
  badgr) stage_badgr ;;
  summary) stage_summary ;;
  wayfast) stage_wayfast ;;
  codecs) stage_codecs ;;
  lr) stage_lr ;;
  quick) stage_quick ;;
  all) stage_clustering; stage_lr; stage_quick; stage_badgr; stage_summary; stage_codecs
       stage_wayfast ;;
  *) echo "usage: $0 clustering|badgr|summary|wayfast|codecs|lr|quick|all" >&2; exit 2 ;;
esac

#!/usr/bin/env bash
# docs/recordings.md's figures: `fedec import` checked against the synthetic world's
# truth, and a federation trained on imported labels against one trained on the truth.
#   1. fedec synth --raw-bags: each robot's raw log as a ROS 1 bag, with the simulator's
#      labels of the same frames (the truth);
#   2. fedec import of each bag (camera.toml from synth, /bumper as the collision topic);
#   3. fedec compare-labels: path IoU, mu/nu error per terrain, and the "mixed" folder
#      (imported labels on the training rows, the truth on the validation rows);
#   4. fedec experiment on the truth fleet and on the mixed fleet, once per initial-model
#      seed (SEEDS): both validated on the same truth labels of the same rows;
#   5. recordings_label_floor.py: the label disagreement on those rows in loss units.
# Usage: tools/scripts/recordings_study.sh [OUT]
#   (ROBOTS, FRAMES, ROUNDS, EPOCHS, LR, SEED = the fleet's, SEEDS = the experiments';
#   TABLES_ONLY=1: only print the tables of what OUT already holds)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fedec="${FEDEC:-$root/build/tools/fedec/fedec}"
out="${1:-/tmp/fedec-recordings}"
robots="${ROBOTS:-6}" frames="${FRAMES:-80}" rounds="${ROUNDS:-3}" epochs="${EPOCHS:-2}"
lr="${LR:-0.001}" seed="${SEED:-5}" seeds="${SEEDS:-1 2}"
if [[ -z "${TABLES_ONLY:-}" ]]; then
  rm -rf "$out"
  mkdir -p "$out"
  "$fedec" synth --out "$out/fleet" --robots "$robots" --new-robots 0 --samples-min 4 \
    --samples-max 4 --seed "$seed" --raw-bags --raw-bag-frames "$frames" > "$out/synth.txt"
  raw="$out/fleet/raw"
  for dir in "$raw"/robot-*/; do
    id="$(basename "$dir")"
    "$fedec" import --config "$dir/camera.toml" --topics-collision /bumper \
      --out "$dir/imported" --json "$out/import-$id.json" "$dir/recording.bag" > /dev/null
    "$fedec" compare-labels --truth "$dir/truth" --imported "$dir/imported" \
      --mixed-out "$dir/mixed" --json "$out/compare-$id.json" > /dev/null
  done
  mkdir -p "$out/mixed_fleet"
  python3 - "$raw/fleet.json" "$out/mixed_fleet/fleet.json" <<'PY'
import json, sys
fleet = json.load(open(sys.argv[1]))
for r in fleet["robots"]:
    r["dir"] = "../fleet/raw/" + r["id"] + "/mixed"
json.dump(fleet, open(sys.argv[2], "w"), indent=2)
PY
  # Seed-major, so that a run cut short still leaves complete pairs.
  # Both runs of a seed are scored with the truth run's loss weights (WayFAST's w_bin over
  # its training labels): the mixed run's own would come from the imported labels.
  for s in $seeds; do
    weights=""
    for what in truth mixed; do
      data="$raw"
      [[ $what == mixed ]] && data="$out/mixed_fleet"
      "$fedec" experiment --data "$data" --model wayfast-lite --rounds "$rounds" \
        --local-epochs "$epochs" --learning-rate "$lr" --seed "$s" --sweep-epochs '' \
        --sweep-codecs '' --score-loss-weights "$weights" --out "$out/exp-$what-$s" \
        --json "$out/exp-$what-$s.json" > "$out/exp-$what-$s.txt" 2>&1
      weights="$(python3 -c 'import json,sys; print(",".join(repr(w) for w in json.load(open(sys.argv[1]))["score_loss_weights"]))' "$out/exp-truth-$s.json")"
    done
  done
fi
python3 - "$out" <<'PY'
import glob, json, os, sys
out = sys.argv[1]
terrains, iou_i, iou_u, frames, rows = {}, 0, 0, 0, []
for path in sorted(glob.glob(os.path.join(out, "compare-*.json"))):
    c = json.load(open(path))
    rid = os.path.basename(path)[len("compare-"):-len(".json")]
    rows.append((rid, c["frames"], c["pooled_iou"], c["mean_iou"]))
    iou_i += c["intersection_pixels"]
    frames += c["frames"]
    iou_u += c["truth_pixels"] + c["imported_pixels"] - c["intersection_pixels"]
    for name, t in c["terrains"].items():
        a = terrains.setdefault(name, {"pixels": 0, "mu": 0, "nu": 0, "mub": 0, "nub": 0,
                                       "tmu": t["truth_mu"], "tnu": t["truth_nu"]})
        n = t["pixels"]
        a["pixels"] += n
        a["mu"] += t["mu_mae"] * n; a["nu"] += t["nu_mae"] * n
        a["mub"] += t["mu_bias"] * n; a["nub"] += t["nu_bias"] * n
print("| robot | frames | pooled IoU | mean IoU |\n|---|---|---|---|")
for r in rows:
    print("| %s | %d | %.3f | %.3f |" % r)
print("| all | %d | %.3f | |\n" % (frames, iou_i / max(1, iou_u)))
print("| terrain | true mu | true nu | pixels | mu MAE | mu bias | nu MAE | nu bias |")
print("|---|---|---|---|---|---|---|---|")
for name, a in sorted(terrains.items(), key=lambda kv: -kv[1]["pixels"]):
    n = max(1, a["pixels"])
    print("| %s | %.2f | %.2f | %d | %.3f | %+.3f | %.3f | %+.3f |" % (
        name, a["tmu"], a["tnu"], a["pixels"], a["mu"] / n, a["mub"] / n, a["nu"] / n,
        a["nub"] / n))
print()
modes = ("local", "central", "fedavg", "fedec")
print("| seed | trained on | " + " | ".join(modes) + " |\n|---|---|---|---|---|---|")
runs = {}
for path in sorted(glob.glob(os.path.join(out, "exp-*-*.json"))):
    what, s = os.path.basename(path)[len("exp-"):-len(".json")].split("-")
    runs[(int(s), what)] = {k: json.load(open(path))["modes"][k]["avg_val_loss"] for k in modes}
seeds = sorted({s for s, w in runs if (s, "truth") in runs and (s, "mixed") in runs})
for s in seeds:
    for what, name in (("truth", "simulator labels"), ("mixed", "imported labels")):
        print("| %d | %s | %s |" % (s, name, " | ".join("%.4f" % runs[(s, what)][k] for k in modes)))
    print("| %d | imported - simulator | %s |" % (s, " | ".join(
        "%+.4f" % (runs[(s, "mixed")][k] - runs[(s, "truth")][k]) for k in modes)))
if seeds:
    print()
    print("| mode | simulator, mean of %d seeds | seed range (max - min) | imported, mean | "
          "mean difference |\n|---|---|---|---|---|" % len(seeds))
    for k in modes:
        t = [runs[(s, "truth")][k] for s in seeds]
        m = [runs[(s, "mixed")][k] for s in seeds]
        print("| %s | %.4f | %.4f | %.4f | %+.4f |" % (k, sum(t) / len(t), max(t) - min(t),
              sum(m) / len(m), (sum(m) - sum(t)) / len(t)))
PY
echo
python3 "$root/tools/scripts/recordings_label_floor.py" "$out"

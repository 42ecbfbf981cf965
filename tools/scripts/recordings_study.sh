#!/usr/bin/env bash
# docs/recordings.md's figures: `fedec import` checked against the synthetic world's
# truth, and a federation trained on imported labels against one trained on the truth.
#   1. fedec synth --raw-bags: each robot's raw log as a ROS 1 bag, with the simulator's
#      labels of the same frames (the truth);
#   2. fedec import of each bag (camera.toml from synth, /bumper as the collision topic);
#   3. fedec compare-labels: path IoU, mu/nu error per terrain, and the "mixed" folder
#      (imported labels on the training rows, the truth on the validation rows);
#   4. fedec experiment on the truth fleet and on the mixed fleet: both validated on the
#      same truth labels.
# Usage: tools/scripts/recordings_study.sh [OUT]   (ROBOTS, FRAMES, ROUNDS, EPOCHS, SEED)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fedec="${FEDEC:-$root/build/tools/fedec/fedec}"
out="${1:-/tmp/fedec-recordings}"
robots="${ROBOTS:-3}" frames="${FRAMES:-160}" rounds="${ROUNDS:-3}" epochs="${EPOCHS:-1}"
seed="${SEED:-5}"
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
for what in truth mixed; do
  data="$raw"
  [[ $what == mixed ]] && data="$out/mixed_fleet"
  "$fedec" experiment --data "$data" --model wayfast-lite --rounds "$rounds" \
    --local-epochs "$epochs" --out "$out/exp-$what" --json "$out/exp-$what.json" \
    > "$out/exp-$what.txt" 2>&1
done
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
print("| trained on | local | central | fedavg | fedec |\n|---|---|---|---|---|")
for what in ("truth", "mixed"):
    e = json.load(open(os.path.join(out, "exp-%s.json" % what)))
    m = e["modes"]
    print("| %s | %s |" % ("simulator labels" if what == "truth" else "imported labels",
          " | ".join("%.4f" % m[k]["avg_val_loss"] for k in ("local", "central", "fedavg", "fedec"))))
PY

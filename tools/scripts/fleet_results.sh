#!/usr/bin/env bash
# Regenerates the figures of docs/fleet.md: `fedec bench fleet` at 1,000 and 10,000
# badgr-lite robots and at 100 robots of the paper-scale wayfast preset, each JSON file
# with a "provenance" field (command, commit, date, CPU model, cores) and a provenance.json
# beside them. Needs an otherwise idle machine: the figures are times.
#
#   tools/scripts/fleet_results.sh [OUT_DIR]     # default docs/fleet/<commit>
#
# Environment: FEDEC_BIN (default build/tools/fedec/fedec; its fedec-server is found
# beside it or in the build tree), FEDEC_COMMIT (default HEAD, +dirty for local edits),
# FEDEC_FLEET_RUNS (which of "1000 1000-own 10000 wayfast" to run, default all four).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fedec="${FEDEC_BIN:-$root/build/tools/fedec/fedec}"
commit="${FEDEC_COMMIT:-$(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- . ':!docs' || echo '+dirty')}"
out="${1:-$root/docs/fleet/$commit}"
runs="${FEDEC_FLEET_RUNS:-1000 1000-own 10000 wayfast}"
cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -n1)"
family="$(sed -n 's/^cpu family[^:]*: //p' /proc/cpuinfo | head -n1)"
model="$(sed -n 's/^model[^:]*: //p' /proc/cpuinfo | head -n1)"
cores="$(nproc)"
ulimit -n "$(ulimit -Hn)"
mkdir -p "$out"

# bench NAME ARGS...: one `fedec bench fleet` run into OUT/NAME.json, with its provenance.
bench() {
  local name="$1"; shift
  local cmd=(bench fleet "$@")
  echo "fleet_results: fedec ${cmd[*]}" >&2
  "$fedec" "${cmd[@]}" --json "$out/$name.json" 2> "$out/$name.log"
  python3 - "$out/$name.json" "fedec ${cmd[*]}" "$commit" "$cpu (family $family model $model)" \
    "$cores" <<'PY'
import datetime, json, sys
path, cmd, commit, cpu, cores = sys.argv[1:]
with open(path) as f:
    j = json.load(f)
j["provenance"] = {"command": cmd, "commit": commit, "cpu": cpu, "cores": int(cores),
                   "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")}
with open(path, "w") as f:
    json.dump(j, f, indent=2)
    f.write("\n")
PY
}

for run in $runs; do
  case "$run" in
    1000) bench fleet-1000 --robots 1000 --model badgr-lite --rounds 3 ;;
    1000-own) bench fleet-1000-own-updates --robots 1000 --model badgr-lite --rounds 3 \
                --update-variants 0 ;;
    10000) bench fleet-10000 --robots 10000 --model badgr-lite --rounds 2 --round-deadline-s 3000 ;;
    wayfast) bench fleet-wayfast-100 --robots 100 --model wayfast --rounds 1 ;;
    *) echo "fleet_results: unknown run '$run' (1000, 1000-own, 10000, wayfast)" >&2; exit 2 ;;
  esac
done
python3 - "$out" <<'PY'
import glob, json, os, sys
rows = []
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    j = json.load(open(path))
    if "per_round" not in j:
        continue
    rows.append((os.path.basename(path), j["robots"], j["model"], j["update_variants"],
                 j["round_s_median"], j["upload_phase_s_median"], j["models_phase_s_median"],
                 j["server_peak_rss_mb"], j["server_threads_peak"]))
for r in rows:
    print("%-32s %6d %-10s variants %3d  round %7.1f s  upload %6.1f s  models %6.1f s  "
          "peak rss %6.0f MB  threads %d" % r)
PY

#!/usr/bin/env bash
# What a clean build costs: configures a new build folder of the tree at SRC (no ccache),
# builds the demo's three binaries (fedec, fedec-server, fedec-robot), then everything else,
# and prints one JSON object with the wall and CPU (user + sys) seconds of each phase and
# the number of compiler runs. The CPU seconds are what a busy shared machine inflates
# least; on an otherwise idle machine with N cores the wall time is about CPU / N.
#
#   tools/scripts/build_time.sh SRC LABEL [cmake options...]
#   tools/scripts/build_time.sh . unity-pch                      # the defaults
#   tools/scripts/build_time.sh . plain -DFEDEC_UNITY=OFF -DFEDEC_PCH=OFF
#
# Environment: FEDEC_JOBS (nproc). The build folder is SRC/build-time (removed first).
set -euo pipefail
if (($# < 2)); then sed -n '2,12p' "$0" >&2; exit 2; fi
src="$(cd "$1" && pwd)"; label="$2"; shift 2
dir="$src/build-time"
jobs="${FEDEC_JOBS:-$(nproc)}"
rm -rf "$dir"
cmake -S "$src" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFEDEC_WERROR=ON "$@" > /dev/null
export CCACHE_DISABLE=1

# timed CMD...: prints "WALL_S CPU_S" of CMD (its output goes to $dir/build.log).
timed() {
  local start end
  start=$(date +%s.%N)
  if ! /usr/bin/time -f "%U %S" -o "$dir/.time" "$@" >> "$dir/build.log" 2>&1; then
    tail -n 30 "$dir/build.log" >&2
    exit 1
  fi
  end=$(date +%s.%N)
  read -r user sys < "$dir/.time"
  python3 -c "print(round($end - $start, 1), round($user + $sys, 1))"
}

echo "build_time: $label: the demo's binaries in $dir with $jobs jobs" >&2
read -r demo_wall demo_cpu < <(timed cmake --build "$dir" -j "$jobs" --target fedec fedec-server fedec-robot)
echo "build_time: $label: everything else" >&2
read -r rest_wall rest_cpu < <(timed cmake --build "$dir" -j "$jobs")
count() { ninja -C "$dir" -t commands "$@" | grep -c -- ' -c ' || true; }
python3 - "$label" "$demo_wall" "$demo_cpu" "$rest_wall" "$rest_cpu" \
    "$(count fedec fedec-server fedec-robot)" "$(count)" "$jobs" "$*" <<'PY'
import json, os, subprocess, sys, datetime
label, dw, dc, rw, rc, nd, na, jobs, opts = sys.argv[1:]
cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
model = next((l.split(":", 1)[1].strip() for l in cpu.splitlines() if l.startswith("Model name")), "?")
print(json.dumps({
    "label": label, "cmake_options": opts, "jobs": int(jobs),
    "demo": {"wall_s": float(dw), "cpu_s": float(dc), "compiles": int(nd)},
    "everything": {"wall_s": round(float(dw) + float(rw), 1),
                   "cpu_s": round(float(dc) + float(rc), 1), "compiles": int(na)},
    "load_average_at_end": os.getloadavg()[0],
    "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    "cpu": model, "cores": os.cpu_count()}))
PY

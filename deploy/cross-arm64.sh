#!/usr/bin/env bash
# fedec for 64-bit ARM robots (aarch64, e.g. NVIDIA Jetson): installs what it needs
# (only what is missing), cross-builds fedec-robot, fedec, fedec-server and the unit tests
# of every library they link, runs those tests under qemu-user, runs a short federation
# (fedec-server on the host, two aarch64 fedec-robot daemons under qemu-user, loopback)
# and compares the training losses of the two architectures. Safe to run again.
#
#   deploy/cross-arm64.sh                 # deps build test federation losses
#   deploy/cross-arm64.sh build test      # only these steps, in this order
#   deploy/cross-arm64.sh golden          # rewrite tests/data/cross_arch/{x86_64,aarch64}
#   deploy/cross-arm64.sh --help
#
# Steps:
#   deps        host packages: g++-aarch64-linux-gnu, qemu-user-static, mmdebstrap (missing
#               ones only; refuses an install that would remove a host package), and the
#               arm64 sysroot: Debian 12's arm64 builds of every package fedec uses,
#               unpacked into $FEDEC_ARM64_SYSROOT by mmdebstrap (no foreign architecture is
#               added to the host's dpkg, so nothing of the host's changes).
#   build       configure $FEDEC_ARM64_BUILD_DIR with cmake/aarch64-linux-gnu.cmake (with
#               -Werror when CI=true, like deploy/bootstrap.sh) and build the binaries and
#               the unit-test binaries.
#   test        ctest of those unit tests, each run under qemu-aarch64-static (but the
#               two that start another aarch64 binary by path: exec_tests below).
#   federation  fedec-server (host build) and two aarch64 fedec-robot daemons under qemu,
#               one round of badgr-lite on a small synthetic fleet; fails unless both robots
#               upload, the round aggregates and both install the cluster model.
#   losses      fedec bench train on both builds with the same seed; prints the largest
#               relative loss difference and fails above FEDEC_ARM64_LOSS_RTOL (docs/arm64.md
#               derives the default).
#   estimate    the FLOP count of a training step per preset and the step time to expect on
#               Jetson-class CPUs from published figures (an estimate: docs/arm64.md).
#   golden      writes the cross-architecture golden sets (tests/cross_arch/golden_cases.h)
#               of both builds into tests/data/cross_arch/.
#
# Environment: FEDEC_ARM64_BUILD_DIR (build-arm64), FEDEC_ARM64_SYSROOT
# ($FEDEC_ARM64_BUILD_DIR/sysroot), FEDEC_BUILD_DIR (the host build, build), FEDEC_JOBS
# (nproc), FEDEC_ARM64_PORT (7490), FEDEC_ARM64_LOSS_RTOL (3e-4), FEDEC_ARM64_CTEST_ARGS
# (more ctest arguments for the test step, e.g. "-R ^Dbscan" or "--stop-time 06:00:00").
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FEDEC_ARM64_BUILD_DIR:-$root/build-arm64}"
sysroot="${FEDEC_ARM64_SYSROOT:-$build/sysroot}"
host_build="${FEDEC_BUILD_DIR:-$root/build}"
jobs="${FEDEC_JOBS:-$(nproc)}"
port="${FEDEC_ARM64_PORT:-7490}"
loss_rtol="${FEDEC_ARM64_LOSS_RTOL:-3e-4}"
qemu=(qemu-aarch64-static -L "$sysroot")

host_packages=(g++-aarch64-linux-gnu qemu-user-static mmdebstrap)
# Debian 12 arm64 packages of the sysroot: deploy/bootstrap.sh's libraries, for arm64.
arm64_packages=(
  libc6-dev libstdc++-12-dev
  libeigen3-dev libopencv-dev libsuitesparse-dev zlib1g-dev
  libsodium-dev libssl-dev libcli11-dev libtomlplusplus-dev libspdlog-dev libfmt-dev
  nlohmann-json3-dev libsqlite3-dev libsystemd-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librosbag-storage-dev libroscpp-core-dev libstd-msgs-dev libsensor-msgs-dev
  libnav-msgs-dev libgeometry-msgs-dev
)
# The product binaries, the golden writer and the unit tests of the libraries they link.
targets=(
  fedec-robot fedec fedec-server make_cross_arch_golden
  base_test tensor_test nn_test models_test data_test embed_test fl_test net_test
  recording_test ros1_bag_test proto_test alloc_cap_test robot_test robot_daemon_test nav_test
  server_test
  state_store_test state_store_power_loss_test cross_arch_golden_test
  sim_test raw_log_test dataset_bag_test recording_check_test nav_eval_test bench_upload_test
  bench_fleet_test
  experiment_test
)
# Tests that start another aarch64 binary of the build by path (fedec, fedec-server,
# fedec-robot): qemu-user runs one process and the host kernel cannot exec an aarch64
# child without a binfmt_misc handler, which a shared or container host often lacks.
# They run on the host; the federation step runs the daemons under qemu instead.
exec_tests=(
  'BenchFleet.TinyFleetCompletesRoundsWithDeltasAndReportsTheServer'
  'TinyFleet.TcpThroughTheDaemonsGivesTheSameModelsAsInproc'
)

log() { echo "cross-arm64: $*"; }
die() { echo "cross-arm64: error: $*" >&2; exit 1; }

step_deps() {
  local missing=() p
  for p in "${host_packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]})); then
    local sudo_cmd=()
    if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
    export DEBIAN_FRONTEND=noninteractive
    "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=900 update -qq
    local removals
    removals=$(apt-get -s -o DPkg::Lock::Timeout=900 install --no-install-recommends \
               "${missing[@]}" | grep '^Remv' || true)
    [[ -z "$removals" ]] || die "installing ${missing[*]} would remove host packages:
$removals"
    log "installing ${missing[*]}"
    "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=900 install -y -qq \
      --no-install-recommends "${missing[@]}"
  fi
  make_sysroot
}

# The sysroot is remade only when the package list changes (its stamp file).
make_sysroot() {
  local stamp="$sysroot/.fedec-arm64-packages" want="${arm64_packages[*]}"
  if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
    log "sysroot $sysroot is up to date"
    sysroot_alternatives "$sysroot"
    return
  fi
  log "making the arm64 sysroot $sysroot (${#arm64_packages[@]} packages and dependencies)"
  rm -rf "$sysroot.tmp"
  mkdir -p "$(dirname "$sysroot")"
  local include
  include=$(IFS=,; echo "${arm64_packages[*]}")
  mmdebstrap --quiet --arch=arm64 --variant=extract --include="$include" bookworm \
    "$sysroot.tmp"
  # Absolute symlinks (libz.so -> /lib/...) would point into the host: make them relative.
  local link target
  while IFS= read -r -d '' link; do
    target=$(readlink "$link")
    ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$sysroot.tmp$target")" "$link"
  done < <(find "$sysroot.tmp" -type l -lname '/*' -print0)
  sysroot_alternatives "$sysroot.tmp"
  echo "$want" > "$sysroot.tmp/.fedec-arm64-packages"
  rm -rf "$sysroot"
  mv "$sysroot.tmp" "$sysroot"
}

# mmdebstrap's extract variant runs no maintainer scripts, so the links that
# update-alternatives would make are missing: libblas.so.3 and liblapack.so.3 (needed by
# OpenCV and SuiteSparse) point at the reference BLAS/LAPACK, as on a fresh Debian.
sysroot_alternatives() {
  local lib dir="$1/usr/lib/aarch64-linux-gnu" so
  for lib in blas lapack; do
    for so in "lib$lib.so.3" "lib$lib.so"; do
      if [[ -e "$dir/$lib/$so" && ! -e "$dir/$so" ]]; then ln -sfn "$lib/$so" "$dir/$so"; fi
    done
  done
}

step_build() {
  [[ -f "$sysroot/.fedec-arm64-packages" ]] || die "no sysroot at $sysroot: run the deps step"
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_TOOLCHAIN_FILE="$root/cmake/aarch64-linux-gnu.cmake" \
      -DFEDEC_ARM64_SYSROOT="$sysroot" -DFEDEC_NATIVE=OFF \
      -DFEDEC_WERROR="$([[ ${CI:-} == true ]] && echo ON || echo OFF)"
  fi
  log "building ${#targets[@]} targets in $build with $jobs jobs"
  local start=$SECONDS
  cmake --build "$build" -j "$jobs" --target "${targets[@]}"
  log "build took $((SECONDS - start)) s"
}

step_test() {
  # Only the tests of the binaries built above (others are *_NOT_BUILT placeholders);
  # the tests that start other binaries by path (cli., deploy., fuzz., reliability.,
  # tools.) are the host's.
  local start=$SECONDS exclude
  exclude="_NOT_BUILT\$|^(cli|deploy|fuzz|reliability|tools)\\.$(printf '|^%s$' "${exec_tests[@]}")"
  # shellcheck disable=SC2086 # FEDEC_ARM64_CTEST_ARGS is a list of ctest arguments.
  ctest --test-dir "$build" -j "$jobs" --output-on-failure -E "$exclude" \
    ${FEDEC_ARM64_CTEST_ARGS:-}
  log "tests took $((SECONDS - start)) s under qemu"
}

# The host's fedec and fedec-server (deploy/bootstrap.sh builds them if missing).
host_tools() {
  if [[ ! -x "$host_build/tools/fedec/fedec" || ! -x "$host_build/server/fedec-server" ]]; then
    FEDEC_BUILD_DIR="$host_build" FEDEC_BUILD_TARGETS="fedec fedec-server" \
      "$root/deploy/bootstrap.sh"
  fi
}

step_federation() {
  host_tools
  local out="$build/federation" fedec="$host_build/tools/fedec/fedec"
  rm -rf "$out"
  mkdir -p "$out/logs"
  "$fedec" synth --out "$out/fleet" --robots 2 --new-robots 0 --samples-min 24 \
    --samples-max 32 --seed 3 > "$out/logs/synth.log" 2>&1
  local robots r
  robots=$(sed -n 's/.*"id": "\(robot-[0-9]*\)".*/\1/p' "$out/fleet/fleet.json")
  for r in $robots; do
    "$fedec" keygen --robot "$r" --server-keys "$out/keys.toml" --out "$out/$r.key" > /dev/null
  done
  "$host_build/server/fedec-server" --listen "127.0.0.1:$port" --state-dir "$out/server" \
    --keys "$out/keys.toml" --model badgr-lite --expected-robots 2 --min-robots 2 \
    --round-deadline-s 900 > "$out/logs/server.log" 2>&1 &
  local server_pid=$! pids=() start=$SECONDS
  trap 'kill '"$server_pid"' 2>/dev/null || true' EXIT
  sleep 1
  for r in $robots; do
    "${qemu[@]}" "$build/robot/fedec-robot" --id "$r" --key-file "$out/$r.key" \
      --server "127.0.0.1:$port" --data "$out/fleet/$r" --state-dir "$out/robots/$r" \
      --model badgr-lite --local-epochs 1 --batch 8 --rounds 1 --codec int8 \
      > "$out/logs/$r.log" 2>&1 &
    pids+=($!)
  done
  local failed=0 pid
  for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
  kill "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
  trap - EXIT
  grep -E "closing|aggregated" "$out/logs/server.log" | sed 's/^.*\] //' || true
  for r in $robots; do
    log "$r (aarch64): $(grep -oE '(cluster|local) model: validation loss [0-9.]+' \
      "$out/logs/$r.log" | tail -1 || echo 'no model installed')"
    grep -qE '(cluster|local) model: validation loss' "$out/logs/$r.log" || failed=1
  done
  grep -q aggregated "$out/logs/server.log" || failed=1
  ((failed == 0)) || die "the federation did not complete a round: logs in $out/logs"
  log "federation: one round with two aarch64 robots in $((SECONDS - start)) s (logs $out/logs)"
}

step_losses() {
  host_tools
  local out="$build/losses" preset
  mkdir -p "$out"
  for preset in badgr-lite wayfast-lite; do
    "$host_build/tools/fedec/fedec" bench train --model "$preset" --batch 4 --iters 5 \
      --warmup 0 --threads 1 --json "$out/$preset.x86_64.json" > /dev/null 2>&1
    "${qemu[@]}" "$build/tools/fedec/fedec" bench train --model "$preset" --batch 4 --iters 5 \
      --warmup 0 --threads 1 --json "$out/$preset.aarch64.json" > /dev/null 2>&1
    python3 - "$out/$preset.x86_64.json" "$out/$preset.aarch64.json" "$loss_rtol" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
rtol = float(sys.argv[3])
worst = max(abs(x - y) / max(abs(x), 1e-30) for x, y in zip(a["losses"], b["losses"]))
print(f"cross-arm64: {a['model']}: losses x86_64 {a['losses']}")
print(f"cross-arm64: {a['model']}: losses aarch64 {b['losses']}")
print(f"cross-arm64: {a['model']}: step GFLOP {a['step_gflop']:.4f} (aarch64 {b['step_gflop']:.4f}),"
      f" largest relative loss difference {worst:.2e} (tolerance {rtol:g})")
sys.exit(0 if worst <= rtol and a["step_gflop"] == b["step_gflop"] else 1)
EOF
  done
}

# FLOP count of a training step per preset (fedec bench train's step_gflop, batch 16, the
# robot's default) and the step time to expect on Jetson-class CPUs: an ESTIMATE, not a
# measurement. Peak FP32 per core = 16 FLOP/cycle x clock for Arm Cortex-A78AE (two
# 128-bit NEON FMA pipes; Arm Cortex-A78 Software Optimization Guide) at the clocks of
# NVIDIA's Jetson AGX Orin Series Technical Brief v1.2 and the Jetson Orin Nano data
# sheet; fedec's share of peak is taken from this host's measured single-thread GFLOP/s
# against its own peak (FEDEC_HOST_PEAK_GFLOPS_PER_CORE, default 78.2 = 32 FLOP/cycle x
# 2.445 GHz, AMD Zen 3 with AVX2 FMA).
step_estimate() {
  host_tools
  local out="$build/estimate" preset
  mkdir -p "$out"
  for preset in badgr-lite wayfast-lite badgr wayfast; do
    "$host_build/tools/fedec/fedec" bench train --model "$preset" --batch 16 --iters 2 \
      --warmup 1 --threads 1 --json "$out/$preset.json" > /dev/null 2>&1
  done
  python3 - "$out" "${FEDEC_HOST_PEAK_GFLOPS_PER_CORE:-78.2}" <<'EOF2'
import json, sys
out, host_peak = sys.argv[1], float(sys.argv[2])
cpus = [("Jetson AGX Orin 64GB, 12x A78AE @ 2.2 GHz", 12, 2.2),
        ("Jetson Orin Nano 8GB, 6x A78AE @ 1.5 GHz", 6, 1.5)]
print("| preset | step GFLOP (batch 16) | host step (1 thread) | share of host peak |"
      + "".join(f" {n}: 1 core / all cores (ESTIMATE) |" for n, _, _ in cpus))
print("|---|---|---|---|" + "---|" * len(cpus))
for preset in ["badgr-lite", "wayfast-lite", "badgr", "wayfast"]:
    r = json.load(open(f"{out}/{preset}.json"))
    gflop, step_s = r["step_gflop"], r["step_ms_min"] / 1e3
    share = gflop / step_s / host_peak
    cells = []
    for _, cores, ghz in cpus:
        one = gflop / (share * 16 * ghz)
        cells.append(f" {one:.2f} s / {one / cores:.3f} s |")
    print(f"| {preset} | {gflop:.3f} | {step_s:.3f} s | {100 * share:.1f} % |" + "".join(cells))
EOF2
}

step_golden() {
  host_tools
  cmake --build "$host_build" -j "$jobs" --target make_cross_arch_golden
  "$host_build/tests/cross_arch/make_cross_arch_golden" --out "$root/tests/data/cross_arch/x86_64"
  "${qemu[@]}" "$build/tests/cross_arch/make_cross_arch_golden" \
    --out "$root/tests/data/cross_arch/aarch64"
}

steps=("$@")
if ((${#steps[@]} == 0)); then steps=(deps build test federation losses); fi
for s in "${steps[@]}"; do
  case "$s" in
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    deps|build|test|federation|losses|estimate|golden) ;;
    *) die "unknown step '$s' (deps, build, test, federation, losses, estimate, golden;" \
           "--help)" ;;
  esac
done
for s in "${steps[@]}"; do
  log "== $s =="
  step_start=$SECONDS
  "step_$s"
  log "step $s took $((SECONDS - step_start)) s"
done

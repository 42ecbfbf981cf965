#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) in build-fuzz/ and
# runs each for FEDEC_FUZZ_SECONDS (default 60 s: RELIABILITY.md B1's CI bar; the release
# bar is 3600) from a scratch copy of its committed corpus. Exits non-zero on any crash,
# leak, OOM or timeout, leaving the failing input in the output folder. CI runs it after
# deploy/test.sh.
#
#   deploy/fuzz.sh                                  # every target, 60 s each
#   FEDEC_FUZZ_SECONDS=3600 deploy/fuzz.sh blob_stream server_session
#
# Environment: FEDEC_FUZZ_BUILD_DIR (build-fuzz), FEDEC_FUZZ_OUT (a new temporary folder:
# the grown corpora, failing inputs, logs and fuzz.json with each target's figures).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${FEDEC_FUZZ_SECONDS:-60}"
out="${FEDEC_FUZZ_OUT:-$(mktemp -d /tmp/fedec-fuzz.XXXXXX)}"
if [[ ! "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz: FEDEC_FUZZ_SECONDS must be a positive whole number of seconds, got '$seconds'" >&2
  exit 2
fi
all_targets=(frame_decoder blob_decoder blob_stream server_session)
targets=("$@")
((${#targets[@]})) || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  if [[ ! -d "$root/tests/fuzz/corpus/$t" ]]; then
    echo "fuzz: no target '$t' (known: ${all_targets[*]})" >&2
    exit 2
  fi
done

# bootstrap.sh installs clang and libFuzzer's runtime with the other packages; CC/CXX
# choose the compiler when the build folder is first configured.
CC=clang CXX=clang++ FEDEC_BUILD_DIR="$build_dir" \
  FEDEC_BUILD_TARGETS="${targets[*]/%/_fuzz}" "$root/deploy/bootstrap.sh"
if ! grep -q 'CMAKE_CXX_COMPILER_ID:.*Clang\|CMAKE_CXX_COMPILER:.*clang' \
    "$build_dir/CMakeCache.txt"; then
  echo "fuzz: $build_dir was configured with another compiler than clang; remove it" >&2
  exit 2
fi

mkdir -p "$out"
echo "fuzz: ${#targets[@]} targets x ${seconds} s, output in $out"
# A libFuzzer final statistic (-print_final_stats=1) from a target's log.
stat() { sed -n "s/^stat::$2: *//p" "$1" | tail -1; }

failed=0
json="["
for t in "${targets[@]}"; do
  corpus="$out/corpus/$t"
  mkdir -p "$corpus" "$out/artifacts/$t"
  cp "$root/tests/fuzz/corpus/$t/"* "$corpus/"
  log="$out/$t.log"
  rc=0
  "$build_dir/tests/fuzz/${t}_fuzz" -max_total_time="$seconds" -malloc_limit_mb=512 \
    -rss_limit_mb=2048 -timeout=25 -print_final_stats=1 \
    -artifact_prefix="$out/artifacts/$t/" "$corpus" > "$log" 2>&1 || rc=$?
  execs="$(stat "$log" number_of_executed_units)"
  cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)"
  rss="$(stat "$log" peak_rss_mb)"
  files="$(find "$corpus" -type f | wc -l)"
  echo "fuzz: $t rc $rc, ${execs:-0} executions, corpus $files files, edge coverage ${cov:-0}"
  if ((rc != 0)); then
    failed=1
    echo "fuzz: $t FAILED; the last lines of $log:" >&2
    tail -n 30 "$log" >&2
  fi
  [[ "$json" == "[" ]] || json+=","
  json+="{\"target\":\"$t\",\"seconds\":$seconds,\"rc\":$rc,\"executions\":${execs:-0},"
  json+="\"corpus_files\":$files,\"edge_coverage\":${cov:-0},\"peak_rss_mb\":${rss:-0}}"
done
echo "$json]" > "$out/fuzz.json"
echo "fuzz: figures in $out/fuzz.json"
exit "$failed"

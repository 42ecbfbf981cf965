#!/usr/bin/env bash
# Runs the tests whose results depend on floating-point rounding (ctest label `numerics`)
# under each instruction-set build, so that a change that only passes with one CPU's
# rounding is caught before it lands (tests/numerics/README.md). Exits non-zero on any
# failure.
#
#   deploy/numerics.sh                    # the x86-64 baseline and -march=native
#   FEDEC_NUMERICS_ARCHS="x86-64 x86-64-v2" deploy/numerics.sh
#   FEDEC_FP_AUDIT=1 deploy/numerics.sh   # also list every exact FP comparison
#
# The default build (x86-64-v3, in build/) is deploy/test.sh's. The baseline x86-64 build
# has neither FMA nor vectors wider than 128 bits, so its rounding differs from the
# default's wherever an operation's order or contraction depends on the CPU; a native
# build differs again, with AVX-512 (Eigen's kernels use its 512-bit packets) and even
# without it: GCC's tuning for the host changes which loops are vectorised and how (the
# SparseLdlt failure of issue 18 came from -march=znver3 on a Zen 3 without AVX-512;
# docs/portability.md). Each build lives in build-numerics-<arch>/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/bootstrap.sh" > /dev/null  # packages, and the default build

archs="${FEDEC_NUMERICS_ARCHS:-x86-64 native}"

audit_args=()
if [[ "${FEDEC_FP_AUDIT:-0}" == "1" ]]; then audit_args=(-DFEDEC_FP_AUDIT=ON); fi
jobs="${FEDEC_JOBS:-$(nproc)}"
status=0
for arch in $archs; do
  dir="$root/build-numerics-$arch"
  echo "numerics: -march=$arch in $dir"
  cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFEDEC_ARCH="$arch" \
    -DFEDEC_UNITY="${FEDEC_UNITY:-OFF}" \
    "${audit_args[@]}" > /dev/null
  cmake --build "$dir" -j "$jobs" --target numerics_tests
  log="$dir/fp_audit.tsv"
  rm -f "$log"
  if ! FEDEC_FP_AUDIT_LOG="$log" ctest --test-dir "$dir" -L numerics -j "$jobs" \
      --output-on-failure --timeout 600; then
    status=1
  fi
  if [[ -f "$log" ]]; then
    echo "numerics: exact comparisons of non-integer floating-point values ($log):"
    awk -F'\t' '$3 == "fractional" { print "  " $1 "\t" $4 }' "$log" | sort -u
  fi
done
exit "$status"

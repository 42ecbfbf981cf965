#!/usr/bin/env bash
# Builds fedec (deploy/bootstrap.sh) and runs every test with ctest; exits non-zero on
# any failure. Extra arguments go to ctest (e.g. -R Config, -L unit).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_BUILD_DIR:-$root/build}"
"$root/deploy/bootstrap.sh"
cd "$build_dir"
ctest --output-on-failure -j "${FEDEC_TEST_JOBS:-$(nproc)}" --timeout 600 "$@"

#!/usr/bin/env bash
# Builds fedec (deploy/bootstrap.sh) and runs every test with ctest; exits non-zero on
# any failure, and on any skipped test not listed in tests/allowed_skips.txt
# (deploy/check_skips.py). Extra arguments go to ctest (e.g. -R Config, -L unit).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_BUILD_DIR:-$root/build}"
"$root/deploy/bootstrap.sh"
cd "$build_dir"
reliability_json="$build_dir/tests/reliability/reliability_fast.json"
rm -f "$reliability_json"
log="$build_dir/ctest.log"
set +e
ctest --output-on-failure -j "${FEDEC_TEST_JOBS:-$(nproc)}" --timeout 600 "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
/usr/bin/python3 "$root/deploy/check_skips.py" "$log" "$root/tests/allowed_skips.txt" \
  "$reliability_json" || status=1
exit "$status"

#!/bin/bash
# tools/scripts/table3.sh end to end on the real fedec binary, kept short: the two parking
# oracle cells, one trial of at most 5 s each; then the report maker's refusals.
# Usage: table3_test.sh SOURCE_DIR FEDEC_BINARY
set -euo pipefail
src=$1 fedec=$2
work=$(mktemp -d /tmp/fedec_table3_XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

run=("$src/tools/scripts/table3.sh" --fedec "$fedec" --out "$work/cells" --trials 1
     --max-trial-s 5 --cells "wayfast_parking_oracle badgr_parking_oracle")
"${run[@]}" >"$work/first.txt"
for cell in wayfast_parking_oracle badgr_parking_oracle; do
  [ -f "$work/cells/$cell/r.json" ] || fail "no r.json for $cell"
  ls "$work/cells/$cell"/*.png >/dev/null || fail "no trial PNG for $cell"
done
grep -Eq '^\| parking \| oracle \| [01]/1 \| [01]/1 \|$' "$work/cells/report.md" ||
  fail "report lacks the parking oracle row: $(cat "$work/cells/report.md")"
grep -q '"kind": "badgr"' "$work/cells/table3.json" || fail "summary lacks the badgr cell"

# A second run resumes: finished cells are kept, not re-run.
"${run[@]}" >"$work/second.txt"
[ "$(grep -c 'done before, kept' "$work/second.txt")" = 2 ] || fail "cells re-run: $(cat "$work/second.txt")"

# Bad input is refused with the offending value named.
expect_refusal() {  # expected-text command...
  local want=$1; shift
  if "$@" >"$work/out.txt" 2>&1; then fail "accepted: $*"; fi
  grep -q -- "$want" "$work/out.txt" || fail "'$*' did not name '$want': $(cat "$work/out.txt")"
}
expect_refusal "bad cell 'mpc_forest_oracle'" "$src/tools/scripts/table3.sh" --fedec "$fedec" \
  --out "$work/x" --cells mpc_forest_oracle
expect_refusal "needs --wayfast-models" "$src/tools/scripts/table3.sh" --fedec "$fedec" \
  --out "$work/x" --cells wayfast_forest_local
expect_refusal "'/nonexistent' has no models/" "$src/tools/scripts/table3.sh" --fedec "$fedec" \
  --out "$work/x" --badgr-models /nonexistent
mkdir -p "$work/broken/wayfast_forest_local"
echo '{"world": "forest"' >"$work/broken/wayfast_forest_local/r.json"
expect_refusal "wayfast_forest_local/r.json" /usr/bin/python3 "$src/tools/scripts/table3_report.py" \
  --cells "$work/broken" --out "$work/r.md"
echo '{"world": "forest", "model": "m"}' >"$work/broken/wayfast_forest_local/r.json"
expect_refusal "lacks the fields \['trials'" /usr/bin/python3 "$src/tools/scripts/table3_report.py" \
  --cells "$work/broken" --out "$work/r.md"
echo "table3.sh: 2 cells, resume, 5 refusals: ok"

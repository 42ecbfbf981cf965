#!/bin/sh
# tools/scripts/long_functions.py: (1) on a fixture whose function lengths are known it
# reports exactly the long ones, with their lengths, and exits 1 for one not allowed;
# (2) on the tree, with tools/scripts/long_functions_allowed.txt, it exits 0.
set -eu
src=$1
python=$2
script="$src/tools/scripts/long_functions.py"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/lib"

# body LINES: a function body of LINES - 2 statement lines (the header and brace add 2).
body() {
  i=2
  while [ "$i" -lt "$1" ]; do echo "  x += $i;  // { a brace in a comment"; i=$((i + 1)); done
}
{
  echo '#include <string>'
  echo 'namespace fedec {'
  echo 'namespace {'
  echo 'int Short(int x) {'; body 10; echo '}'
  echo '}  // namespace'
  echo 'struct Widget {'
  echo '  Widget(int a) : a_{a}, b_("{") {'; body 61; echo '  }'
  echo '  int a_; std::string b_;'
  echo '};'
  echo 'const int kTable[] = {1, 2, 3};'
  echo 'int Widget2::Long(int x) {'; body 62; echo '}'
  echo 'const char* kRaw = R"x(} } {)x";'
  echo 'int Exactly(int x) {'; body 60; echo '}'
  echo '}  // namespace fedec'
} > "$tmp/lib/fixture.cc"
echo 'TEST_LIKE(never_scanned) {' > "$tmp/lib/fixture_test.cc"
body 100 >> "$tmp/lib/fixture_test.cc"; echo '}' >> "$tmp/lib/fixture_test.cc"

status=0
"$python" "$script" --root "$tmp" lib > "$tmp/out.txt" 2>/dev/null || status=$?
expected=$(printf '%s\n' "   62  lib/fixture.cc:80  Widget2::Long" "   61  lib/fixture.cc:16  Widget")
if [ "$status" -ne 0 ] || [ "$(cat "$tmp/out.txt")" != "$expected" ]; then
  echo "fixture: expected exit 0 and"; echo "$expected"; echo "got exit $status and"
  cat "$tmp/out.txt"; exit 1
fi
echo 'lib/fixture.cc Widget  # allowed for the test' > "$tmp/allowed.txt"
status=0
"$python" "$script" --root "$tmp" --allowed "$tmp/allowed.txt" lib > "$tmp/out.txt" \
  2> "$tmp/err.txt" || status=$?
if [ "$status" -ne 1 ] || ! grep -q 'lib/fixture.cc Widget2::Long' "$tmp/err.txt"; then
  echo "fixture with an allowed list: expected exit 1 naming Widget2::Long, got $status:"
  cat "$tmp/out.txt" "$tmp/err.txt"; exit 1
fi

# The tree.
"$python" "$script" --root "$src" --allowed "$src/tools/scripts/long_functions_allowed.txt"

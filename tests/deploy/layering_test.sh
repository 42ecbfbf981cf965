#!/usr/bin/env bash
# The layering checker (check_layering.py) on small fixture trees, so that we know it
# fails when it should: a clean two-wing tree passes, evaluation using the product
# passes, and each planted violation (an include, a direct link, a link through an
# INTERFACE library, a product library linking the test-support library) fails with a
# line naming it.
#
#   layering_test.sh CHECKER
set -euo pipefail

checker="$1"
export PYTHON3="${PYTHON3:-python3}"
work="$(mktemp -d /tmp/fedec-layering-test.XXXXXX)"
trap 'rm -rf "$work"' EXIT
failures=0

# A tree shaped like fedec's: product common/base, robot/nav (a library gathered by an
# INTERFACE target as fedec::common is), an executable in robot/; evaluation tools/sim,
# tools/nav and tests/support.
make_tree() {
  local t="$1"
  mkdir -p "$t"/{common/base,robot/nav,tools/sim,tools/nav,tests/support}
  cat > "$t/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.25)
project(fixture CXX)
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(common/base)
add_subdirectory(tools/sim)
add_subdirectory(tests/support)
add_subdirectory(robot/nav)
add_subdirectory(robot)
add_subdirectory(tools/nav)
EOF
  echo 'add_library(base STATIC base.cc)' > "$t/common/base/CMakeLists.txt"
  printf 'add_library(gather INTERFACE)\ntarget_link_libraries(gather INTERFACE base)\n' \
    >> "$t/common/base/CMakeLists.txt"
  echo 'add_library(sim STATIC world.cc)' > "$t/tools/sim/CMakeLists.txt"
  echo 'add_library(support STATIC child.cc)' > "$t/tests/support/CMakeLists.txt"
  printf 'add_library(planner STATIC mpc.cc)\ntarget_link_libraries(planner PUBLIC gather)\n' \
    > "$t/robot/nav/CMakeLists.txt"
  printf 'add_executable(daemon main.cc)\ntarget_link_libraries(daemon PRIVATE planner)\n' \
    > "$t/robot/CMakeLists.txt"
  printf 'add_library(trials STATIC trial.cc)\ntarget_link_libraries(trials PUBLIC planner sim support)\n' \
    > "$t/tools/nav/CMakeLists.txt"
  echo 'int Base() { return 1; }' > "$t/common/base/base.cc"
  echo 'int World() { return 2; }' > "$t/tools/sim/world.cc"
  echo 'int Child() { return 3; }' > "$t/tests/support/child.cc"
  printf '#include "common/base/base.h"\nint Mpc() { return 4; }\n' > "$t/robot/nav/mpc.cc"
  echo 'int main() { return 0; }' > "$t/robot/main.cc"
  printf '#include "robot/nav/mpc.h"\n#include "tools/sim/world.h"\nint Trial() { return 5; }\n' \
    > "$t/tools/nav/trial.cc"
}

# expect NAME WANT_EXIT PATTERN TREE: runs the checker on TREE.
expect() {
  local name="$1" want="$2" pattern="$3" tree="$4" out rc=0
  out="$("${PYTHON3:-python3}" "$checker" "$tree" 2>&1)" || rc=$?
  if [[ "$rc" -ne "$want" ]] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL $name: exit $rc (want $want), output:"
    echo "$out"
    failures=$((failures + 1))
  else
    echo "ok   $name: exit $rc, $(grep -E -- "$pattern" <<<"$out" | head -1)"
  fi
}

fresh() { rm -rf "$work/$1"; make_tree "$work/$1"; echo "$work/$1"; }

t="$(fresh clean)"
expect "a clean tree passes (evaluation uses the product)" 0 "0 violation" "$t"

t="$(fresh include)"
echo '#include "tools/sim/world.h"' >> "$t/robot/nav/mpc.cc"
expect "a product file including an evaluation header fails" 1 \
  "include: robot/nav/mpc.cc:3 includes tools/sim/world.h" "$t"

t="$(fresh angle_include)"
echo '#include <tests/support/child.h>' >> "$t/common/base/base.cc"
expect "an angle-bracket include of test support fails" 1 \
  "include: common/base/base.cc:2 includes tests/support/child.h" "$t"

t="$(fresh direct_link)"
echo 'target_link_libraries(planner PUBLIC sim)' >> "$t/robot/nav/CMakeLists.txt"
expect "a product library linking an evaluation one fails" 1 \
  "link: planner \(robot/nav\) depends on sim \(tools/sim\)" "$t"

t="$(fresh interface_link)"
echo 'target_link_libraries(gather INTERFACE sim)' >> "$t/common/base/CMakeLists.txt"
expect "a link through an INTERFACE library fails (and reaches the daemon)" 1 \
  "link: daemon \(robot\) depends on sim \(tools/sim\)" "$t"

t="$(fresh support_link)"
echo 'target_link_libraries(base PUBLIC support)' >> "$t/common/base/CMakeLists.txt"
expect "a product library linking the test-support library fails" 1 \
  "link: base \(common/base\) depends on support \(tests/support\)" "$t"

t="$(fresh broken)"
echo 'this is not cmake(' >> "$t/CMakeLists.txt"
expect "a tree CMake cannot configure is an error, not a pass" 2 "could not configure" "$t"

if [[ "$failures" -ne 0 ]]; then
  echo "layering_test: $failures case(s) failed"
  exit 1
fi
echo "layering_test: every case behaved"

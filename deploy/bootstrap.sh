#!/usr/bin/env bash
# Installs the Debian packages fedec needs (only those missing), then configures and
# builds fedec into build/. Safe to run again: a second run only rebuilds what changed.
#
#   deploy/bootstrap.sh            # Release build in build/
#   FEDEC_BUILD_DIR=out FEDEC_CMAKE_ARGS="-DFEDEC_SANITIZE=ON" deploy/bootstrap.sh
#   FEDEC_PACKAGES=build deploy/bootstrap.sh   # what the binaries need, no tests
#
# FEDEC_PACKAGES: `all` (default) installs everything the tests need too and builds with
# tests; `build` (deploy/demo.sh) installs only what building the binaries needs and
# configures without tests, which on a fresh machine saves a third of the install
# (docs/build-and-ci.md). A later run with `all` turns the tests back on.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_BUILD_DIR:-$root/build}"

# Build tools, the named libraries (Eigen, OpenCV, SuiteSparse, zlib), the libraries
# that do a job better than code of ours (crypto, CLI, config, logging, JSON, SQLite,
# systemd notify), Debian's ROS 1 bag library with the message packages (common/recording;
# the python tools run `rosbag check` in ros1_bag_test) and the test frameworks.
build_packages=(
  build-essential cmake ninja-build pkg-config ccache git systemd
  libeigen3-dev libsuitesparse-dev zlib1g-dev
  # The four OpenCV modules fedec uses: libopencv-dev would pull in every module (VTK,
  # GDAL, Qt), 200 packages more (cmake/FedecDependencies.cmake).
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-dnn-dev
  libsodium-dev libssl-dev libcli11-dev libtomlplusplus-dev libspdlog-dev libfmt-dev
  nlohmann-json3-dev libsqlite3-dev libsystemd-dev
  librosbag-storage-dev libroscpp-core-dev libstd-msgs-dev libsensor-msgs-dev
  libnav-msgs-dev libgeometry-msgs-dev
)
test_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev
  # Network namespaces and their shaping (the reliability suite, the veth tests).
  iproute2 nftables
  python3-rosbag python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
  # The fuzz targets' clang build (deploy/fuzz.sh).
  clang libclang-rt-14-dev
  # What tests name as their reference: scikit-learn's DBSCAN (tests/common/fl), and the
  # python3 of deploy/check_skips.py and the table3 report test.
  python3 python3-sklearn
)
case "${FEDEC_PACKAGES:-all}" in
  all) packages=("${build_packages[@]}" "${test_packages[@]}"); with_tests=ON ;;
  build) packages=("${build_packages[@]}"); with_tests=OFF ;;
  *) echo "bootstrap: FEDEC_PACKAGES is '${FEDEC_PACKAGES}', not all or build" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  apt=("${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=900)
  "${apt[@]}" update -qq
  "${apt[@]}" install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake_args=(-DCMAKE_BUILD_TYPE="${FEDEC_BUILD_TYPE:-Release}" -DFEDEC_BUILD_TESTS="$with_tests")
if [[ "${CI:-}" == "true" ]]; then
  cmake_args+=(-DFEDEC_WERROR=ON)
fi
# shellcheck disable=SC2206  # word splitting of extra args is intended
cmake_args+=(${FEDEC_CMAKE_ARGS:-})

if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  # FEDEC_UNITY (libraries in unity batches) and FEDEC_PCH (the tests' precompiled header)
  # are CMake's defaults, ON: faster clean builds (docs/portability.md). FEDEC_UNITY=OFF
  # suits work that edits one library file after another.
  cmake -S "$root" -B "$build_dir" -G Ninja -DFEDEC_UNITY="${FEDEC_UNITY:-ON}" \
    "${cmake_args[@]}"
else
  cmake "$build_dir" "${cmake_args[@]}" > /dev/null
fi
jobs="${FEDEC_JOBS:-$(nproc)}"
# FEDEC_BUILD_TARGETS: build only these targets (deploy/demo.sh needs the three binaries,
# not the tests); empty builds everything.
# shellcheck disable=SC2206  # a space-separated list of target names
targets=(${FEDEC_BUILD_TARGETS:-})
echo "bootstrap: building ${targets[*]:-everything} in $build_dir with $jobs jobs"
if ((${#targets[@]})); then
  cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j "$jobs"
fi

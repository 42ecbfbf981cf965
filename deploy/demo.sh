#!/usr/bin/env bash
# The main job on built-in defaults: builds fedec, then runs what fedec can do so far.
# It prints only results that were computed in this run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_BUILD_DIR:-$root/build}"
"$root/deploy/bootstrap.sh"
bin="$build_dir"

echo
echo "== fedec, as built =="
"$bin/tools/fedec/fedec" version
echo
echo "== the daemons' configuration (defaults, as deploy/config documents them) =="
"$bin/server/fedec-server" --print-config | grep -v '^#' | grep -v '^$'
echo
echo "Not built yet, so not run: the synthetic fleet, training, the federation of"
echo "fedec-server with 9 fedec-robot daemons, and the Local/Central/FedAvg/Fed-EC report."
echo "They arrive with the issues for the NN engine, the data, the protocol and the daemons."

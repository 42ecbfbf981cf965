#!/usr/bin/env bash
# deploy/demo.sh as on a fresh Debian 12 machine: makes a new `mmdebstrap --variant=apt
# bookworm` chroot (not timed: it stands for the machine; needs root and the mmdebstrap
# package), clones REF of this repository into it, then times `deploy/demo.sh` there:
# the package install from deb.debian.org, the clean build of the three binaries (no
# ccache in the chroot) and the run. Every output line gets the seconds since the start.
#
#   sudo tools/scripts/fresh_machine_demo.sh [REF] [CHROOT_DIR]   # HEAD, /tmp/fedec-fresh
#
# Prints the phase times (install, build, run) and the whole; the log is CHROOT_DIR.log.
# The chroot's network is the host's: the demo's port (7470) must be free.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ref="${1:-HEAD}"
root="${2:-/tmp/fedec-fresh}"
log="$root.log"
rm -rf "$root"
mmdebstrap --quiet --variant=apt bookworm "$root" \
  "deb http://deb.debian.org/debian bookworm main" \
  "deb http://deb.debian.org/debian bookworm-updates main" \
  "deb http://deb.debian.org/debian-security bookworm-security main"
git clone -q "$repo" "$root/root/fedec"
git -C "$root/root/fedec" checkout -q "$ref"
echo "fresh_machine_demo: $(git -C "$root/root/fedec" log --oneline -1), $(date -u +%FT%TZ)," \
  "load $(cut -d' ' -f1-3 /proc/loadavg)"
mounts=(proc sys dev dev/pts)
for m in "${mounts[@]}"; do mount --bind "/$m" "$root/$m"; done
trap 'for m in dev/pts dev sys proc; do umount "$root/$m" || true; done' EXIT
start=$(date +%s)
if ! chroot "$root" env -i HOME=/root TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    bash -c 'cd /root/fedec && deploy/demo.sh' 2>&1 |
    while IFS= read -r line; do echo "$(($(date +%s) - start)) $line"; done > "$log"; then
  tail -n 30 "$log" >&2
  echo "fresh_machine_demo: deploy/demo.sh failed (log: $log)" >&2
  exit 1
fi
total=$(($(date +%s) - start))
# Phase boundaries: bootstrap's "building" line, then the demo's first step.
built=$(grep -m1 ' bootstrap: building ' "$log" | cut -d' ' -f1)
ran=$(grep -m1 ' == 1\. ' "$log" | cut -d' ' -f1)
echo "fresh_machine_demo: install ${built:-?} s, build $((${ran:-0} - ${built:-0})) s," \
  "run $((total - ${ran:-0})) s, deploy/demo.sh $total s (log: $log)"

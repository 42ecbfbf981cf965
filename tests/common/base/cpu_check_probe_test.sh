#!/bin/sh
# The start-up CPU check, end to end: cpu_check_probe is built for x86-64-v4 (AVX-512).
# On a CPU with AVX-512 it must run; on one without, it must exit 1 with the message
# naming the missing extensions, not die of SIGILL (exit 132).
probe="$1"
out=$("$probe" 2>&1)
status=$?
if grep -qw avx512f /proc/cpuinfo && grep -qw avx512bw /proc/cpuinfo &&
   grep -qw avx512dq /proc/cpuinfo && grep -qw avx512vl /proc/cpuinfo; then
  [ "$status" -eq 0 ] && echo "$out" | grep -q "cpu_check_probe ran" && exit 0
  echo "FAIL: on an AVX-512 CPU the probe should run; status $status: $out"; exit 1
fi
if [ "$status" -eq 1 ] && echo "$out" | grep -q "built for -march=x86-64-v4, but this CPU lacks avx512f"; then
  echo "ok: $out"; exit 0
fi
echo "FAIL: without AVX-512 the probe should exit 1 with the CPU check's message; status $status: $out"
exit 1

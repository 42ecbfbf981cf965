#!/usr/bin/env bash
# The main job on built-in defaults: builds fedec, writes the paper's default fleet (9
# robots in forest, park and parking, plus 2 that join later), starts fedec-server and 9
# fedec-robot daemons on loopback with 12 Mbit/s uplinks, runs the federation for a few
# rounds, lets the 2 late robots join, and prints what happened; then runs the paper's
# comparison (fedec experiment: Local / Central / FedAvg / Fed-EC) on the same fleet at a
# small size and prints its table. Every figure it prints is computed in this run.
#
#   deploy/demo.sh                       # defaults below
#   FEDEC_DEMO_ROUNDS=5 FEDEC_DEMO_MODEL=wayfast-lite deploy/demo.sh
#   FEDEC_DEMO_EXPERIMENT=0 deploy/demo.sh   # the federation only
#   FEDEC_DEMO_EXP_TRANSPORT=tcp deploy/demo.sh  # the comparison through the daemons too
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${FEDEC_BUILD_DIR:-$root/build}"
out="${FEDEC_DEMO_OUT:-$root/out/demo}"
model="${FEDEC_DEMO_MODEL:-badgr-lite}"
rounds="${FEDEC_DEMO_ROUNDS:-3}"
epochs="${FEDEC_DEMO_EPOCHS:-1}"
codec="${FEDEC_DEMO_CODEC:-int8}"
port="${FEDEC_DEMO_PORT:-7470}"
# The comparison's size: 6 rounds of E = 2 on a quarter of each robot's samples (Local and
# Central train one epoch per round, FedAvg and Fed-EC E per round: the paper's budget
# rule at a fifth of its rounds), Adam lr 1e-3, no E or codec sweeps. The training costs
# what 3 rounds on half the samples did (36 x 0.25 = 18 x 0.5 robot-epochs); lr 1e-3 is
# the pick of a sweep on a validation fleet that is never reported (docs/experiment.md:
# at lr 1e-4 this budget leaves Local at the untrained model's loss). The untrained
# model's loss is printed beside the table. The full runs are in docs/experiment.md.
experiment="${FEDEC_DEMO_EXPERIMENT:-1}"
exp_rounds="${FEDEC_DEMO_EXP_ROUNDS:-6}"
exp_epochs="${FEDEC_DEMO_EXP_EPOCHS:-2}"
exp_fraction="${FEDEC_DEMO_EXP_FRACTION:-0.25}"
exp_lr="${FEDEC_DEMO_EXP_LR:-1e-3}"
exp_sweep="${FEDEC_DEMO_EXP_SWEEP:-}"
exp_codecs="${FEDEC_DEMO_EXP_CODECS:-}"
# inproc: the comparison's FedAvg and Fed-EC run the server's Federation in the experiment's
# process with simulated robots (fast; step 3 already runs the real daemons); tcp runs
# them through fedec-server and one fedec-robot daemon per robot each round, with the same
# numbers (a test checks they are bit-identical) and more time.
exp_transport="${FEDEC_DEMO_EXP_TRANSPORT:-inproc}"

# The three binaries only, and only the packages they need: the tests are deploy/test.sh's.
FEDEC_PACKAGES=build FEDEC_BUILD_TARGETS="fedec fedec-server fedec-robot" \
  "$root/deploy/bootstrap.sh"
fedec="$build_dir/tools/fedec/fedec"
start=$(date +%s)
rm -rf "$out"
mkdir -p "$out/logs"

echo
echo "== 1. the fleet: fedec synth (9 robots + 2 that join later) =="
"$fedec" synth --out "$out/fleet" --seed 1 | tail -n 13

echo
echo "== 2. keys: fedec keygen for every robot =="
robots=$(sed -n 's/.*"id": "\(robot-[0-9]*\)".*/\1/p' "$out/fleet/fleet.json")
late=$(grep -B4 '"joins_later": true' "$out/fleet/fleet.json" | sed -n 's/.*"id": "\(robot-[0-9]*\)".*/\1/p')
for r in $robots; do
  "$fedec" keygen --robot "$r" --server-keys "$out/keys.toml" --out "$out/$r.key" > /dev/null
done
echo "$(echo "$robots" | wc -w) robot keys in $out/keys.toml"

echo
echo "== 3. the federation: fedec-server + 9 fedec-robot daemons, $rounds rounds of $model =="
"$build_dir/server/fedec-server" --listen "127.0.0.1:$port" --state-dir "$out/server" \
  --keys "$out/keys.toml" --model "$model" --expected-robots 9 --min-robots 6 \
  --round-deadline-s 600 > "$out/logs/server.log" 2>&1 &
server_pid=$!
trap 'kill $server_pid 2>/dev/null || true; kill $(jobs -p) 2>/dev/null || true' EXIT
sleep 1
pids=()
for r in $robots; do
  if echo "$late" | grep -qx "$r"; then continue; fi
  "$build_dir/robot/fedec-robot" --id "$r" --key-file "$out/$r.key" --server "127.0.0.1:$port" \
    --data "$out/fleet/$r" --state-dir "$out/robots/$r" --model "$model" \
    --local-epochs "$epochs" --rounds "$rounds" --upload-mbps 12 --codec "$codec" \
    > "$out/logs/$r.log" 2>&1 &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid"; done
grep -E "closing|aggregated" "$out/logs/server.log" | sed 's/^.*\] //'

echo
echo "== 4. the late robots join: embedding only, no training =="
for r in $late; do
  "$build_dir/robot/fedec-robot" --id "$r" --key-file "$out/$r.key" --server "127.0.0.1:$port" \
    --data "$out/fleet/$r" --state-dir "$out/robots/$r" --model "$model" --join \
    > "$out/logs/$r.log" 2>&1
  echo "$r: $(grep -oE 'joined: .*' "$out/logs/$r.log" | tail -1 || true)"
done

echo
echo "== 5. results =="
"$fedec" status --server "127.0.0.1:$port" --key-file "$out/$(echo "$robots" | head -1).key" \
  --json "$out/status.json" > /dev/null
printf "%-10s %-9s %-8s %-14s %s\n" robot env cluster uploaded_bytes "last validation loss (null cluster = noise; late robots upload nothing)"
for r in $robots; do
  env=$(grep -A2 "\"dir\": \"$r\"" "$out/fleet/fleet.json" | sed -n 's/.*"environment": "\(.*\)".*/\1/p' || true)
  cluster=$(grep -A1 "\"cluster\"" "$out/status.json" | grep -B1 "\"$r\"" | sed -n 's/.*"cluster": \(.*\),/\1/p' || true)
  bytes=$(grep -B3 "\"id\": \"$r\"" "$out/status.json" | sed -n 's/.*"bytes_received": \([0-9]*\).*/\1/p' || true)
  loss=$(grep -oE '(cluster|local|joined cluster|no cluster: initial) model: validation loss [0-9.]+' "$out/logs/$r.log" | tail -1 || true)
  printf "%-10s %-9s %-8s %-14s %s\n" "$r" "$env" "${cluster:--}" "${bytes:-0}" "${loss:--}"
done
echo
echo "Logs: $out/logs/; server state: $out/server; status: $out/status.json"
echo "Federation run time: $(( $(date +%s) - start )) s"
kill $server_pid 2>/dev/null || true
wait $server_pid 2>/dev/null || true

if [ "$experiment" = 1 ]; then
  echo
  echo "== 6. the comparison: fedec experiment on the same fleet ($model, ${exp_rounds} rounds," \
       "E = ${exp_epochs}, ${exp_fraction} of each robot's samples, lr ${exp_lr}," \
       "transport $exp_transport) =="
  echo "(progress: $out/logs/experiment.log)"
  exp_start=$(date +%s)
  "$fedec" experiment --data "$out/fleet" --model "$model" --rounds "$exp_rounds" \
    --local-epochs "$exp_epochs" --data-fraction "$exp_fraction" --learning-rate "$exp_lr" \
    --sweep-epochs "$exp_sweep" \
    --sweep-codecs "$exp_codecs" --codec "$codec" --transport "$exp_transport" \
    --out "$out/experiment" --json "$out/experiment.json" 2> "$out/logs/experiment.log"
  echo "Report: $out/experiment/report.md (figures and models/<mode>/<robot>.blob beside it)"
  echo "Experiment run time: $(( $(date +%s) - exp_start )) s"
fi
echo
echo "Total run time: $(( $(date +%s) - start )) s"
echo
echo "The full, paper-sized comparison (30 rounds; Local and Central 30 epochs, FedAvg and"
echo "Fed-EC E = 5 local epochs per round; every sample; the E sweep 1, 2, 5, 10 and the four"
echo "codecs; many hours on 2 cores, days with the paper-scale presets wayfast and badgr):"
echo "  $fedec experiment --data $out/fleet --model wayfast-lite --budget paper \\"
echo "    --extra-modes ifca,cfl --out out/paper-wayfast-lite   # and --model badgr-lite, ..."
echo "  (every result file of docs/experiment.md: tools/scripts/experiment_results.sh all)"
echo "  (add --transport tcp to run FedAvg and Fed-EC through fedec-server and fedec-robot daemons)"
echo
echo "Not run here: the upload benchmark against raw data at 12 Mbit/s:"
echo "  $fedec bench upload --rate-mbps 12 --model wayfast"

#!/bin/sh
# End to end through the command-line contracts of DESIGN.md section 3: `fedec synth`
# writes a small fleet, `fedec embed` reads one robot's folder and writes its mean
# embedding as JSON. Usage: synth_embed_cli_test.sh FEDEC_BINARY
set -eu
fedec="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$fedec" synth --out "$dir/fleet" --robots 3 --new-robots 1 --samples-min 4 --samples-max 6 \
    --height 48 --width 64 --seed 9 --json "$dir/synth.json" > "$dir/synth.out"
grep -q "frames/s" "$dir/synth.out"
grep -q '"frames_per_s"' "$dir/synth.json"
grep -q '"joins_later": true' "$dir/fleet/fleet.json"
grep -q '"environment": "parking"' "$dir/fleet/fleet.json"
head -1 "$dir/fleet/robot-02/data.csv" | grep -q '^color,depth,path,mu,nu,actions,collision,done$'
"$fedec" embed --data "$dir/fleet/robot-02" --embedder imagestats --json "$dir/embed.json" \
    > "$dir/embed.out"
grep -q '"embedder":"imagestats"' "$dir/embed.json"
grep -q '"dim":65' "$dir/embed.json"
grep -q '"embedding":\[' "$dir/embed.json"
# A broken folder is refused with the file and the row named, exit code 1.
rm "$dir/fleet/robot-02/depth/000001.png"
if "$fedec" embed --data "$dir/fleet/robot-02" 2> "$dir/err.txt"; then exit 1; fi
grep -q "depth/000001.png" "$dir/err.txt"
grep -q "row 1" "$dir/err.txt"
echo "synth + embed CLI: ok"

#!/usr/bin/env bash
# The whole `peduncle predict` command on a real 640x480 capture (307,200 points, NaN holes):
# wall time and peak memory (GNU time), with a paper-config model trained on toy scenes.
#
#   bash tests/bench/predict_command.sh build [MODEL]
set -euo pipefail
build=${1:-build}
peduncle="$build/app/cli/peduncle"
here=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
model=${2:-}
if [ -z "$model" ]; then
  "$build/tests/bench/peduncle_bench_toyclouds" "$tmp" 6 >/dev/null
  model="$tmp/paper.model"
  "$peduncle" train --out "$model" "$tmp"/toy*.ply 2>/dev/null >/dev/null
fi
capture="$here/tests/data/milk_cartoon_all_small_clorox.pcd"
/usr/bin/time -v "$peduncle" predict --json --model "$model" --in "$capture" --out "$tmp/scored.ply" \
  2>"$tmp/time.txt" | tee "$tmp/out.json"
grep -E "Elapsed \(wall clock\)|Maximum resident set size" "$tmp/time.txt"

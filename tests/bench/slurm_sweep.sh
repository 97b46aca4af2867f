#!/usr/bin/env bash
# The paper-preset sweep as a Slurm array job on a one-node cluster on this machine, against
# the local `peduncle tune` of the same grid on the same machine, in the same run.
#
#   bash tests/bench/slurm_sweep.sh BUILD [MAX_SAMPLES [KERNELS]]
#
# The paper preset's 50-50 training clouds, the paper's grid (16 settings per kernel), 3 folds
# grouped by cloud, MAX_SAMPLES fitting points per fit (default 1000). Prints the local and
# the array job's wall time, their ratio, Slurm's overhead per cell (array wall x task slots /
# cells minus the mean cell's own time), and per kernel the mean fit seconds and the exponent
# of fit time in the fitting points between MAX_SAMPLES/2 and MAX_SAMPLES (for extrapolating
# to 50K points; README "Running on a Slurm cluster"). Needs root (the cluster's daemons).
set -euo pipefail
BUILD=$(cd "$1" && pwd)
MAX=${2:-1000}
KERNELS=${3:-linear,rbf,poly}
PEDUNCLE="$BUILD/app/cli/peduncle"
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/../slurm/slurm_cluster.sh"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/peduncle-slurm-bench.XXXXXX")
chmod 755 "$WORK"  # munged, as the munge user, reaches its folder inside
cleanup() {
  slurm_cluster_stop
  rm -rf "$WORK"
}
slurm_cluster_start "$WORK/cluster" || { code=$?; rm -rf "$WORK"; exit $code; }
trap cleanup EXIT
SLOTS=$(nproc)

"$PEDUNCLE" generate --preset paper --out "$WORK/paper" >/dev/null
DATA=(--dataset "$WORK/paper/manifest.json" --split 50-50 --folds 3)
GRID=("${DATA[@]}" --kernels "$KERNELS")
# Features once into a cache both runs read, so they time the grid, not the features.
"$PEDUNCLE" tune --out "$WORK/warm" "${DATA[@]}" --kernels rbf --gammas 0.01 --Cs 1 \
  --max-samples 200 >/dev/null 2>&1
mkdir -p "$WORK/local" "$WORK/local-half"
cp -r "$WORK/warm/cache" "$WORK/local/"
cp -r "$WORK/warm/cache" "$WORK/local-half/"
now() { date +%s.%N; }

half=$((MAX / 2))
# Half the fitting points, for the exponent of fit time (not timed).
"$PEDUNCLE" tune --out "$WORK/local-half" "${GRID[@]}" --max-samples "$half" --threads "$SLOTS" >/dev/null 2>&1
t0=$(now)
"$PEDUNCLE" tune --out "$WORK/local" "${GRID[@]}" --max-samples "$MAX" --threads "$SLOTS" >/dev/null 2>&1
t1=$(now)
mkdir -p "$WORK/plan"
cp -r "$WORK/warm/cache" "$WORK/plan/"
t2=$(now)
JOB=$("$PEDUNCLE" tune --json --plan "$WORK/plan" "${GRID[@]}" --max-samples "$MAX" --submit |
  python3 -c "import json,sys; print(json.load(sys.stdin)['job'])")
"$PEDUNCLE" tune --collect "$WORK/plan" --wait "$JOB" >/dev/null 2>"$WORK/collect.err" ||
  { cat "$WORK/collect.err"; exit 1; }
t3=$(now)

cut -d, -f1-7,9- "$WORK/local/tune.csv" >"$WORK/a"
cut -d, -f1-7,9- "$WORK/plan/tune.csv" >"$WORK/b"
same=$(cmp -s "$WORK/a" "$WORK/b" && echo "equal row for row" || echo "DIFFERENT")

python3 - "$WORK" "$t0" "$t1" "$t2" "$t3" "$SLOTS" "$MAX" "$same" <<'EOF'
import csv, glob, json, math, sys
work, t0, t1, t2, t3, slots, mx, same = sys.argv[1], *map(float, sys.argv[2:6]), int(sys.argv[6]), int(sys.argv[7]), sys.argv[8]
local, array = t1 - t0, t3 - t2
cells = [json.load(open(f)) for f in glob.glob(work + "/plan/cells/*.json")]
cell_s = sum(c["seconds"] for c in cells) / len(cells)
overhead = array * slots / len(cells) - cell_s
print(f"cells {len(cells)} x 3 folds, {mx} fitting points per fit, {slots} task slots")
print(f"local tune     {local:8.1f} s")
print(f"array job      {array:8.1f} s   (submit to collect, best.model included)")
print(f"ratio          {array / local:8.2f}   (array / local)")
print(f"mean cell      {cell_s:8.2f} s   (a task's own time: cache read + 3 fits + scoring)")
print(f"overhead/cell  {overhead:8.2f} s   (array wall x slots / cells - mean cell)")
print(f"tune.csv       {same}")
def fits(path):
    out = {}
    for r in csv.DictReader(open(path)):
        out.setdefault(r["kernel"], []).append(float(r["fit_seconds"]))
    return out
full, half = fits(work + "/local/tune.csv"), fits(work + "/local-half/tune.csv")
for k in sorted(full):
    a, b = sum(full[k]) / len(full[k]), sum(half[k]) / len(half[k])
    e = math.log(a / b) / math.log(2) if a > 0 and b > 0 else float("nan")
    print(f"fit {k:7s} mean {a:7.3f} s at {mx}, {b:7.3f} s at {mx // 2}: exponent {e:4.2f}")
EOF

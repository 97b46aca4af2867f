#!/usr/bin/env bash
# The sample dataset's sweep as a Slurm array job on a one-node cluster on localhost, against a
# local `peduncle tune` of the same grid: tune.csv row for row (fit times aside), the same best
# cell; one task killed while it runs, --collect naming that cell, --resubmit's line completing
# it. Skipped (exit 77, with the reason) when Slurm cannot start here.
#
#   SlurmArrayTest.sh PEDUNCLE SOURCE_DIR
set -euo pipefail
PEDUNCLE=$1
SRC=$2
HERE=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=slurm_cluster.sh
source "$HERE/slurm_cluster.sh"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/peduncle-slurm.XXXXXX")
chmod 755 "$WORK"  # munged, as the munge user, reaches its folder inside
cleanup() {
  if [ -n "${WATCHDOG:-}" ]; then
    kill $(ps -o pid= --ppid "$WATCHDOG") "$WATCHDOG" 2>/dev/null || true
  fi
  slurm_cluster_stop
  rm -rf "$WORK"
}
fail() {
  echo "FAILED: $*"
  for f in "$WORK"/cluster/slurmctld.log "$WORK"/cluster/slurmd.log "$WORK"/plan/logs/*; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  exit 1
}
slurm_cluster_start "$WORK/cluster" || {
  code=$?
  slurm_cluster_stop
  rm -rf "$WORK"
  exit $code
}
trap cleanup EXIT
trap 'echo "FAILED: out of time"; exit 1' TERM
# CTest's timeout kills without a trap: stop ourselves first, daemons and all.
(sleep 115 && kill -TERM $$) >/dev/null 2>&1 &
WATCHDOG=$!

MANIFEST="$SRC/datasets/sample/manifest.json"
GRID=(--dataset "$MANIFEST" --split 50-50 --kernels rbf,linear --gammas 0.01,0.1 --Cs 1,10
      --folds 3 --max-samples 800)
KILLED=3

# The local reference.
"$PEDUNCLE" tune --json --threads 2 --out "$WORK/local" "${GRID[@]}" >"$WORK/local.json" 2>"$WORK/local.err" ||
  fail "local tune: $(cat "$WORK/local.err")"

# The plan, with its own (empty) feature cache: the first tasks compute the features at once.
"$PEDUNCLE" tune --plan "$WORK/plan" "${GRID[@]}" >"$WORK/plan.out" || fail "tune --plan"
grep -q '^#SBATCH --array=0-5$' "$WORK/plan/tune.sbatch" || fail "tune.sbatch has no --array=0-5"

# A copy of the script whose task $KILLED waits before it starts, so it is still running when
# it is cancelled below (the cells are a second or two each).
sed "s/^exec /[ \"\$SLURM_ARRAY_TASK_ID\" = $KILLED ] \&\& sleep 300\nexec /" \
  "$WORK/plan/tune.sbatch" >"$WORK/plan/slow.sbatch"
JOB=$(sbatch --parsable "$WORK/plan/slow.sbatch") || fail "sbatch"
echo "submitted array job $JOB"

state=""
for _ in $(seq 1 90); do
  state=$(squeue -h -j "${JOB}_$KILLED" -o %T 2>/dev/null || true)
  [ "$state" = RUNNING ] && break
  sleep 1
done
[ "$state" = RUNNING ] || fail "task $KILLED never ran (state '$state')"
scancel "${JOB}_$KILLED"
echo "cancelled task ${JOB}_$KILLED while it ran"

# Collect after the job: the killed cell is named, the others are there.
set +e
"$PEDUNCLE" tune --collect "$WORK/plan" --wait "$JOB" --resubmit >"$WORK/collect1.out" 2>"$WORK/collect1.err"
code=$?
set -e
[ $code = 2 ] || fail "--collect with a missing cell exited $code: $(cat "$WORK/collect1.err")"
grep -q "missing cell $KILLED" "$WORK/collect1.err" || fail "--collect did not name cell $KILLED: $(cat "$WORK/collect1.err")"
LINE=$(cat "$WORK/collect1.out")
[ "$LINE" = "sbatch --array=$KILLED $WORK/plan/tune.sbatch" ] || fail "--resubmit printed '$LINE'"
for k in 0 1 2 4 5; do
  [ -f "$WORK/plan/cells/$k.json" ] || fail "cell $k missing after the array job"
done
[ ! -e "$WORK/plan/cells/$KILLED.json" ] || fail "the killed cell left a file"
echo "collect named the missing cell; resubmitting: $LINE"

# The printed line, as a user would run it.
OUT=$(bash -c "$LINE") || fail "resubmit: $OUT"
JOB2=$(echo "$OUT" | awk '/Submitted batch job/ {print $4}')
[ -n "$JOB2" ] || fail "no job id in '$OUT'"
"$PEDUNCLE" tune --json --collect "$WORK/plan" --wait "$JOB2" >"$WORK/collect2.json" 2>"$WORK/collect2.err" ||
  fail "--collect after the resubmit: $(cat "$WORK/collect2.err")"

# Row for row: every column but fit_seconds (the 8th).
cut -d, -f1-7,9- "$WORK/local/tune.csv" >"$WORK/local.rows"
cut -d, -f1-7,9- "$WORK/plan/tune.csv" >"$WORK/plan.rows"
[ "$(wc -l <"$WORK/local.rows")" = 19 ] || fail "local tune.csv has $(wc -l <"$WORK/local.rows") lines, not 1 + 6 x 3"
diff "$WORK/local.rows" "$WORK/plan.rows" || fail "tune.csv differs from the local run's"
for key in kernel gamma C mean_auc_pr; do
  a=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$WORK/local.json" "$key")
  b=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$WORK/collect2.json" "$key")
  [ "$a" = "$b" ] || fail "best $key: local $a, collected $b"
done
[ -s "$WORK/plan/best.model" ] && [ -s "$WORK/plan/heatmap.png" ] || fail "no best.model or heatmap.png"
# The tasks computed each cloud's features once between them (the cache's lock), and left
# nothing but the features in the cache.
computed=$(python3 -c "
import json, glob
print(sum(json.load(open(f))['features_computed'] for f in glob.glob('$WORK/plan/cells/*.json')))")
[ "$computed" = 3 ] || fail "the tasks computed $computed clouds' features, not the 3 training clouds once"
[ "$(ls -A "$WORK/plan/cache" | grep -vc '\.features$')" = 0 ] || fail "the cache holds more than features"
echo "6 cells x 3 folds: tune.csv equals the local run's row for row; best $(python3 -c "import json; j=json.load(open('$WORK/collect2.json')); print(j['kernel'], j['gamma'], j['C'], j['mean_auc_pr'])")"
echo "1 passed, 0 failed"

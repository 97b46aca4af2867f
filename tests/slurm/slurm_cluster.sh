# A one-node Slurm cluster on localhost for tests and benchmarks, sourced by them.
#
#   source slurm_cluster.sh
#   slurm_cluster_start DIR     # munged, slurmctld, slurmd; private config, spool, state in DIR
#   ...sbatch/squeue with SLURM_CONF exported...
#   slurm_cluster_stop          # also run from the EXIT trap the start installs
#
# Debian's slurm-wlm and munge: munged runs as the munge user, slurmctld and slurmd as root
# (ProctrackType=proctrack/linuxproc, TaskPlugin=task/none, SelectType=select/cons_tres), on two
# free ports above 20000. slurm_cluster_start returns 77 with the reason on stdout when the
# cluster cannot start here (not root, packages missing, a daemon that does not come up), so a
# CTest with SKIP_RETURN_CODE 77 reports it as skipped, never as passed.

SLURM_CLUSTER_DIR=""

slurm_cluster_skip() {
  echo "SKIPPED: $*"
  return 77
}

slurm_free_port() {
  # The first port from $1 up that nothing listens on.
  local p=$1
  while ss -Htln "sport = :$p" 2>/dev/null | grep -q . || ss -Htln "sport = :$((p + 1))" 2>/dev/null | grep -q .; do
    p=$((p + 2))
  done
  echo "$p"
}

slurm_pid_of() {
  [ -f "$1" ] && cat "$1" 2>/dev/null || true
}

slurm_cluster_stop() {
  local d=$SLURM_CLUSTER_DIR
  [ -n "$d" ] || return 0
  if [ -f "$d/slurm.conf" ]; then
    SLURM_CONF="$d/slurm.conf" timeout 10 scancel --quiet --user=root >/dev/null 2>&1 || true
  fi
  local pids=()
  for f in "$d/slurmd.pid" "$d/slurmctld.pid" "$d/munge/munged.pid"; do
    local p
    p=$(slurm_pid_of "$f")
    [ -n "$p" ] && kill -0 "$p" 2>/dev/null && pids+=("$p")
  done
  if [ ${#pids[@]} -gt 0 ]; then
    kill "${pids[@]}" 2>/dev/null || true
    for _ in $(seq 1 50); do
      local alive=0
      for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
      [ $alive = 0 ] && break
      sleep 0.2
    done
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  fi
  SLURM_CLUSTER_DIR=""
}

slurm_cluster_start() {
  local d=$1
  [ "$(id -u)" = 0 ] || { slurm_cluster_skip "a one-node Slurm needs root (slurmd runs jobs as their users)"; return 77; }
  local p
  for p in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo ss runuser; do
    command -v "$p" >/dev/null 2>&1 || { slurm_cluster_skip "$p is not installed (bash .ci/install-deps.sh installs slurm-wlm and munge)"; return 77; }
  done
  id munge >/dev/null 2>&1 || { slurm_cluster_skip "no munge user (the munge package makes it)"; return 77; }
  SLURM_CLUSTER_DIR=$d
  trap slurm_cluster_stop EXIT
  mkdir -p "$d/munge" "$d/state" "$d/spool"
  chmod 755 "$d"
  chown munge:munge "$d/munge"
  chmod 700 "$d/munge"
  runuser -u munge -- mungekey --create --keyfile="$d/munge/munge.key" >/dev/null 2>&1 ||
    { slurm_cluster_skip "mungekey could not make a key"; return 77; }
  runuser -u munge -- munged --force --socket="$d/munge/munge.socket" \
    --key-file="$d/munge/munge.key" --pid-file="$d/munge/munged.pid" \
    --log-file="$d/munge/munged.log" --seed-file="$d/munge/munged.seed" >/dev/null 2>&1 ||
    { slurm_cluster_skip "munged did not start: $(tail -n 3 "$d/munge/munged.log" 2>/dev/null)"; return 77; }

  local host cpus mem port
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.8}' /proc/meminfo)
  port=$(slurm_free_port $((20000 + ($$ % 20000) * 2)))
  cat >"$d/slurm.conf" <<EOF
ClusterName=peduncle-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge/munge.socket
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,bf_interval=1
MessageTimeout=20
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$d/slurm.conf"
  slurmctld -c -f "$SLURM_CONF" >/dev/null 2>&1 ||
    { slurm_cluster_skip "slurmctld did not start: $(tail -n 3 "$d/slurmctld.log" 2>/dev/null)"; return 77; }
  slurmd -f "$SLURM_CONF" >/dev/null 2>&1 ||
    { slurm_cluster_skip "slurmd did not start: $(tail -n 3 "$d/slurmd.log" 2>/dev/null)"; return 77; }
  local state=""
  for _ in $(seq 1 120); do
    state=$(timeout 5 sinfo -h -N -o %T 2>/dev/null | head -n 1 || true)
    [ "$state" = idle ] && break
    sleep 0.5
  done
  if [ "$state" != idle ]; then
    slurm_cluster_skip "the node did not come up idle within 60 s (state '$state'): $(tail -n 3 "$d/slurmd.log" 2>/dev/null)"
    return 77
  fi
  echo "slurm: one node ($host, $cpus CPUs, ${mem} MB) up on ports $port-$((port + 1))"
}

# Waits for every task of job $1 to leave the queue (at most $2 seconds).
slurm_wait_job() {
  local job=$1 limit=${2:-120} t=0
  while [ -n "$(squeue -h -r -j "$job" -o %i 2>/dev/null)" ]; do
    sleep 1
    t=$((t + 1))
    [ $t -ge "$limit" ] && return 1
  done
  return 0
}

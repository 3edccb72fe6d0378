#!/usr/bin/env bash
# A private Slurm cluster (munged + slurmctld + one slurmd a node, as root) for the tests.
#   scripts/slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT] [NODES]   start it; prints SLURM_CONF
#   scripts/slurm-cluster.sh down BASE                                   stop it, by the recorded PIDs
# NODES (default 1) slurmd daemons on this one host: one node, "localhost", with every core;
# or several, n1 .. nN, one core each, on ports SLURMD_PORT .. SLURMD_PORT + N - 1, with
# failure detection in seconds (SlurmdTimeout 5, credentials valid 10 s), so that a test can
# lose or freeze a node and see Slurm react within about 20 s.
# Everything (munge key and socket, slurm.conf, state, spool, logs, PID files) lives under
# BASE; nothing under /etc, /run or /var is touched, so two clusters in two directories (on
# other ports) never collide. Each daemon runs in the foreground behind &, so that $! is its
# real PID; down stops exactly those PIDs, never a process found by name.
set -euo pipefail

up() {
  local base=$1 cport=${2:-16817} dport=${3:-16818} nodes=${4:-1}
  local node=localhost cpus sock k
  cpus=$(nproc)
  [[ "$nodes" =~ ^[1-9][0-9]*$ ]] || { echo "error: NODES must be a positive count (got '$nodes')" >&2; exit 2; }
  trap 'rc=$?; [ $rc = 0 ] || down "$base"' EXIT   # no half-started cluster
  mkdir -p "$base"/{etc,state,spool,log,pids,munge}
  chmod 755 "$base" "$base/munge"   # munged: its socket's directory needs o+x
  [ -s "$base/munge/munge.key" ] || mungekey --create --keyfile="$base/munge/munge.key"
  sock="$base/munge/munge.socket.2"
  munged -F --socket="$sock" --key-file="$base/munge/munge.key" \
    --log-file="$base/log/munged.log" --pid-file="$base/munge/munged.pid" \
    --seed-file="$base/munge/munged.seed" --origin=127.0.0.1 >"$base/log/munged.stdout" 2>&1 &
  echo $! >"$base/pids/munged.pid"
  for _ in $(seq 100); do [ -S "$sock" ] && break; sleep 0.1; done
  timeout 5 munge -S "$sock" -n | timeout 5 unmunge -S "$sock" >/dev/null
  local names=("$node") auth="AuthInfo=socket=${sock}" node_lines
  node_lines="NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=1000 State=UNKNOWN"
  local spool="${base}/spool" slurmd_pid="${base}/pids/slurmd.pidfile" slurmd_log="${base}/log/slurmd.log" fast=""
  if [ "$nodes" -gt 1 ]; then
    names=()
    node_lines=""
    for k in $(seq 1 "$nodes"); do
      names+=("n$k")
      node_lines+="NodeName=n$k NodeHostname=localhost NodeAddr=127.0.0.1 Port=$((dport + k - 1)) CPUs=1 RealMemory=500 State=UNKNOWN"$'\n'
    done
    # Each daemon its own files (%n: the node's name), and failures noticed in seconds.
    spool="${base}/spool/%n" slurmd_pid="${base}/pids/slurmd.%n.pidfile" slurmd_log="${base}/log/slurmd.%n.log"
    auth="AuthInfo=socket=${sock},cred_expire=10"
    fast=$'SlurmdTimeout=5\nSlurmctldTimeout=10\nMessageTimeout=5'
  fi
  cat >"$base/etc/slurm.conf" <<CONF
ClusterName=flowarrest-test
SlurmctldHost=${node}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
${auth}
SlurmctldPort=${cport}
SlurmdPort=${dport}
StateSaveLocation=${base}/state
SlurmdSpoolDir=${spool}
SlurmctldPidFile=${base}/pids/slurmctld.pidfile
SlurmdPidFile=${slurmd_pid}
SlurmctldLogFile=${base}/log/slurmctld.log
SlurmdLogFile=${slurmd_log}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=300
${fast}
${SLURM_EXTRA_CONF:-}
${node_lines}
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$base/etc/slurm.conf"
  slurmctld -D -i >"$base/log/slurmctld.stdout" 2>&1 &
  echo $! >"$base/pids/slurmctld.pid"
  for _ in $(seq 100); do timeout 5 scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
  timeout 5 scontrol ping | grep -q UP || { echo "slurmctld is not up" >&2; tail -20 "$base/log/slurmctld.log" >&2; exit 1; }
  mkdir -p "$base/spool"
  for k in "${names[@]}"; do
    mkdir -p "$base/spool/$k"
    # One daemon a line of its own, so that $! is its PID (not a subshell's).
    slurmd -D -N "$k" >"$base/log/slurmd.$k.stdout" 2>&1 &
    echo $! >"$base/pids/slurmd.$k.pid"
  done
  for k in "${names[@]}"; do
    for _ in $(seq 200); do [ "$(timeout 5 sinfo -h -n "$k" -o %t 2>/dev/null)" = idle ] && break; sleep 0.1; done
    [ "$(timeout 5 sinfo -h -n "$k" -o %t)" = idle ] ||
      { echo "node $k is not idle" >&2; sinfo >&2; tail -20 "$base"/log/slurmd*.log >&2; exit 1; }
  done
  trap - EXIT
  echo "SLURM_CONF=$SLURM_CONF"
}

stop_pid() {  # stop_pid BASE NAME: SIGTERM the recorded PID, SIGKILL after 10 s
  local f="$1/pids/$2.pid" p
  [ -f "$f" ] || return 0
  p=$(cat "$f")
  rm -f "$f"
  kill -TERM "$p" 2>/dev/null || return 0
  for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || return 0; sleep 0.1; done
  echo "$2 (pid $p) ignored SIGTERM for 10 s: SIGKILL" >&2
  kill -KILL "$p" 2>/dev/null || true
}

down() {
  local base=$1
  export SLURM_CONF="$base/etc/slurm.conf"
  if [ -f "$SLURM_CONF" ] && [ -f "$base/pids/slurmctld.pid" ] && kill -0 "$(cat "$base/pids/slurmctld.pid")" 2>/dev/null; then
    timeout 10 scancel --user=root 2>/dev/null || true
    for _ in $(seq 150); do   # up to 15 s for the cancelled jobs to leave the queue
      out=$(timeout 5 squeue -h -o %i 2>/dev/null) || break
      [ -z "$out" ] && break
      sleep 0.1
    done
  fi
  local f
  for f in "$base"/pids/slurmd.*.pid; do [ -e "$f" ] && stop_pid "$base" "$(basename "$f" .pid)"; done
  for d in slurmd slurmctld munged; do stop_pid "$base" "$d"; done
  # A killed slurmd leaves its own PID file: gone, so that nothing ever signals a reused PID.
  rm -f "$base"/pids/slurmd*.pidfile
}

case "${1:-}" in
  up) shift; up "${1:?usage: slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT] [NODES]}" "${@:2}" ;;
  down) shift; down "${1:?usage: slurm-cluster.sh down BASE}" ;;
  *) echo "usage: slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT] [NODES] | down BASE" >&2; exit 2 ;;
esac

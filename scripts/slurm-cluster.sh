#!/usr/bin/env bash
# A private single-node Slurm cluster (munged + slurmctld + slurmd, as root) for the tests.
#   scripts/slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT]   start it; prints SLURM_CONF
#   scripts/slurm-cluster.sh down BASE                           stop it, by the recorded PIDs
# Everything (munge key and socket, slurm.conf, state, spool, logs, PID files) lives under
# BASE; nothing under /etc, /run or /var is touched, so two clusters in two directories (on
# other ports) never collide. Each daemon runs in the foreground behind &, so that $! is its
# real PID; down stops exactly those PIDs, never a process found by name.
set -euo pipefail

up() {
  local base=$1 cport=${2:-16817} dport=${3:-16818}
  local node=localhost cpus sock
  cpus=$(nproc)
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
  cat >"$base/etc/slurm.conf" <<CONF
ClusterName=flowarrest-test
SlurmctldHost=${node}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=${sock}
SlurmctldPort=${cport}
SlurmdPort=${dport}
StateSaveLocation=${base}/state
SlurmdSpoolDir=${base}/spool
SlurmctldPidFile=${base}/pids/slurmctld.pidfile
SlurmdPidFile=${base}/pids/slurmd.pidfile
SlurmctldLogFile=${base}/log/slurmctld.log
SlurmdLogFile=${base}/log/slurmd.log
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
${SLURM_EXTRA_CONF:-}
NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$base/etc/slurm.conf"
  slurmctld -D -i >"$base/log/slurmctld.stdout" 2>&1 &
  echo $! >"$base/pids/slurmctld.pid"
  for _ in $(seq 100); do timeout 5 scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
  timeout 5 scontrol ping | grep -q UP || { echo "slurmctld is not up" >&2; tail -20 "$base/log/slurmctld.log" >&2; exit 1; }
  slurmd -D -N "$node" >"$base/log/slurmd.stdout" 2>&1 &
  echo $! >"$base/pids/slurmd.pid"
  for _ in $(seq 200); do [ "$(timeout 5 sinfo -h -n "$node" -o %t 2>/dev/null)" = idle ] && break; sleep 0.1; done
  [ "$(timeout 5 sinfo -h -n "$node" -o %t)" = idle ] || { echo "the node is not idle" >&2; sinfo >&2; tail -20 "$base/log/slurmd.log" >&2; exit 1; }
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
  for d in slurmd slurmctld munged; do stop_pid "$base" "$d"; done
}

case "${1:-}" in
  up) shift; up "${1:?usage: slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT]}" "${@:2}" ;;
  down) shift; down "${1:?usage: slurm-cluster.sh down BASE}" ;;
  *) echo "usage: slurm-cluster.sh up BASE [CTLD_PORT] [SLURMD_PORT] | down BASE" >&2; exit 2 ;;
esac

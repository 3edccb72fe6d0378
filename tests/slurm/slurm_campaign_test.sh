#!/usr/bin/env bash
# Campaigns through a real single-node Slurm cluster (started by the ctest fixture
# slurm_cluster with scripts/slurm-cluster.sh). Usage: slurm_campaign_test.sh CASE FLOWARREST SCRATCH
#   end-to-end   a small refining campaign as job arrays (2 runs a task, 1 task at a time) gives
#                the same runs, results and critical values as the local executor; the
#                scripts say --requeue, and worker.json names the node and the restart count
#   detached     launch --detach (split into arrays of at most MaxArraySize tasks), then
#                campaign sync until done: the same again
#   time-limit   a run longer than its task's time limit is cut (SIGTERM before the limit),
#                resubmitted and resumed from its checkpoint, bit-identical to an uninterrupted run
#   failed-task  array tasks that fail are recorded with the reason from their log, retried up
#                to max_attempts, then the run is failed
#   paths        a campaign of protocol paths (parents) after its parents' campaign, both on
#                Slurm: every child records its parent, and the results are the local executor's
#   spread       on a three-node cluster: the tasks of a refining campaign land on at least two
#                nodes (their worker.json, and campaign status), and the results are the local
#                executor's
#   lost-node    on the three-node cluster: the node running a task is lost mid-run (slurmd,
#                slurmstepd and its descendants SIGKILLed); Slurm requeues the task elsewhere, the
#                run continues from its checkpoint, done once, bit-identical to a local run
#   bad-input    command-line mistakes of the Slurm options: one line, exit 2 (no cluster needed)
# Exit 77 (skipped) only when Slurm is not installed.
set -uo pipefail
CASE=$1 FA=$2 SCRATCH=$3
export SLURM_CONF=${SLURM_CONF:-$SCRATCH/../slurm-cluster/etc/slurm.conf}

fail() { echo "FAIL ($CASE): $*" >&2; exit 1; }
need_cluster() {
  command -v sbatch >/dev/null || { echo "SKIP: Slurm is not installed (scripts/test.sh installs slurmctld, slurmd, slurm-client and munge)"; exit 77; }
  timeout 10 scontrol ping 2>/dev/null | grep -q UP || fail "the test cluster is not up (SLURM_CONF=$SLURM_CONF)"
}

DIR="$SCRATCH/$CASE"
rm -rf "$DIR" && mkdir -p "$DIR" && cd "$DIR" || exit 1

tiny_config() {  # tiny_config NAME MAX_ATTEMPTS: two state points, refined twice
  cat <<JSON
{"name": "$1", "base": {"start": {"kind": "random", "phi": 0.1}, "sample_every": 200},
 "sweep": {"mu_s": [0.3], "stress_ratio": [0.1, 0.8], "pressure": [1e-4], "N": [120], "seeds": 2},
 "duration_tc": 3000, "refinement": {"max_points": 2, "seeds": 1},
 "executor": {"workers": 2, "max_attempts": ${2:-3}}}
JSON
}

# Everything a campaign recorded, without the ids of the executor that ran it.
results() {
  "$FA" query --db "$1" --format csv | cut -d, -f2-8,10- || fail "query $1"
  "$FA" report critical --db "$1" --format csv || fail "report critical $1"
}

same_as_local() {  # same_as_local CONFIG SLURM_DB
  "$FA" campaign launch "$1" --db local.sqlite --quiet >local.out 2>&1 || fail "local campaign: $(tail -3 local.out)"
  results local.sqlite >local.csv
  results "$2" >slurm.csv
  diff local.csv slurm.csv >diff.txt || fail "Slurm and local results differ: $(head -20 diff.txt)"
  [ "$(wc -l <local.csv)" -ge 8 ] || fail "too few results: $(cat local.csv)"
}

case "$CASE" in
  end-to-end)
    need_cluster
    tiny_config e2e >c.json
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --runs-per-task 2 --array-max 1 --poll 1 \
      --sbatch-arg=--comment=e2e-marker --quiet >launch.out 2>&1 || fail "launch: $(tail -5 launch.out)"
    grep -q "runs done, 0 failed" launch.out || fail "launch output: $(cat launch.out)"
    same_as_local c.json s.sqlite
    grep -q ' %1$' s.sqlite.runs/slurm/arrays/*.sbatch 2>/dev/null && fail "throttle in the script"
    ls s.sqlite.runs/slurm/logs/*.out >/dev/null || fail "no task logs"
    [ -z "$(ls s.sqlite.runs/slurm/jobs)" ] || fail "job records left: $(ls s.sqlite.runs/slurm/jobs)"
    # The extra sbatch argument reached Slurm.
    job=$(basename "$(ls s.sqlite.runs/slurm/logs/*.out | head -1)" | cut -d_ -f1)
    scontrol -o show job "$job" | grep -q 'Comment=e2e-marker' || fail "--sbatch-arg not passed: $(scontrol -o show job "$job")"
    # Each task ran 2 runs in turn.
    log=$(ls s.sqlite.runs/slurm/logs/*.out | head -1)
    [ "$(grep -c ': finished' "$log")" = 2 ] || fail "a task did not run 2 runs: $(cat "$log")"
    # The requeue policy is the script's own, and each run's worker.json names its node and
    # the task's restart count (this one-node cluster: the node "localhost", none).
    grep -qx '#SBATCH --requeue' s.sqlite.runs/slurm/arrays/*.sbatch || fail "no explicit requeue policy"
    record=$(cat "$(ls s.sqlite.runs/*/worker.json | head -1)")
    grep -q '"node":"localhost"' <<<"$record" || fail "worker.json names no node: $record"
    grep -q '"restarts":0' <<<"$record" || fail "worker.json has no restart count: $record"
    ;;
  spread)
    # On the three-node cluster (fixture slurm_cluster3): one run a task, so that the tasks of
    # a round run at once on different nodes.
    need_cluster
    tiny_config spread >c.json
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --runs-per-task 1 --poll 1 --quiet >launch.out 2>&1 ||
      fail "launch: $(tail -5 launch.out)"
    nodes=$(cat s.sqlite.runs/*/worker.json | grep -o '"node":"[^"]*"' | sort -u)
    [ "$(wc -l <<<"$nodes")" -ge 2 ] || fail "every task ran on one node: $nodes"
    # campaign status counts the runs of each node, and those of requeued tasks (none here).
    "$FA" campaign status --db s.sqlite >status.out 2>&1 || fail "status: $(cat status.out)"
    line=$(grep '^nodes: ' status.out) || fail "status names no nodes: $(cat status.out)"
    [ "$(grep -o '(\([0-9]*\) runs)' <<<"$line" | wc -l)" -ge 2 ] || fail "status: $line"
    grep -q '; 0 runs in a requeued task$' <<<"$line" || fail "status: $line"
    same_as_local c.json s.sqlite
    ;;
  lost-node)
    # On the three-node cluster: a node is lost mid-run (its slurmd, the job's slurmstepd and
    # everything under it SIGKILLed at once). Slurm requeues the task (--requeue) onto another
    # node, where the run continues from its checkpoint; the campaign completes with every run
    # done once and the results of an uninterrupted local run.
    need_cluster
    cat >c.json <<JSON
{"name": "lost", "base": {"start": {"kind": "random", "phi": 0.1}, "sample_every": 200, "checkpoint_every_seconds": 2},
 "sweep": {"mu_s": [0.3], "stress_ratio": [0.8], "pressure": [1e-4], "N": [400], "seeds": 1},
 "duration_tc": 40000, "refinement": {"max_points": 0}, "executor": {"workers": 1}}
JSON
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --poll 1 --quiet >launch.out 2>&1 &
    manager=$!
    job="" node=""
    for _ in $(seq 300); do
      read -r job node < <(squeue -h -t R -o '%A %N' 2>/dev/null | head -1) && [ -n "$node" ] && break
      sleep 0.1
    done
    [ -n "$node" ] || fail "the task never ran"
    base=$(dirname "$(dirname "$SLURM_CONF")")
    for _ in $(seq 300); do ls s.sqlite.runs/*/out.partial/checkpoint.bin >/dev/null 2>&1 && break; sleep 0.1; done
    sleep 3  # a checkpoint or two into the run
    lost_at=$(date +%s)
    pids=$(cat "$base/pids/slurmd.$node.pid")
    for step in $(pgrep -f "slurmstepd: \[$job"); do pids="$pids $step $(pgrep -P "$step") $(pgrep -P "$(pgrep -P "$step" | tr '\n' ',' | sed 's/,$//')" 2>/dev/null)"; done
    descendants() { local p; for p in "$@"; do echo "$p"; descendants $(pgrep -P "$p"); done; }
    all=$(descendants $pids | sort -u)
    kill -KILL $all 2>/dev/null
    rm -f "$base/pids/slurmd.$node.pid" "$base/pids/slurmd.$node.pidfile"
    resumed_at=""
    for _ in $(seq 1200); do
      now_on=$(squeue -h -j "$job" -t R -o %N 2>/dev/null)
      if [ -n "$now_on" ] && [ "$now_on" != "$node" ]; then resumed_at=$(date +%s); break; fi
      sleep 0.1
    done
    [ -n "$resumed_at" ] || fail "the task was not started again on another node within 120 s"
    wait $manager || fail "the campaign did not complete after node $node was lost: $(tail -5 launch.out)"
    done_at=$(date +%s)
    record=$(cat s.sqlite.runs/*/worker.json)
    grep -q '"restarts":1' <<<"$record" || fail "the task was not requeued once: $record"
    grep -q "\"node\":\"$node\"" <<<"$record" && fail "the requeued task ran on the lost node again: $record"
    [ "$("$FA" query --db s.sqlite --sql "SELECT count(*) FROM runs WHERE status = 'done'" --format csv | tail -1)" = 1 ] ||
      fail "the run is not done once"
    "$FA" campaign launch c.json --db local.sqlite --quiet >local.out 2>&1 || fail "local campaign: $(tail -3 local.out)"
    results local.sqlite >local.csv
    results s.sqlite >slurm.csv
    diff local.csv slurm.csv >diff.txt || fail "the requeued run differs from the uninterrupted one: $(head -20 diff.txt)"
    echo "lost-node: node $node lost; the task ran again on $now_on $((resumed_at - lost_at)) s later and was done" \
         "$((done_at - lost_at)) s after the loss; bit-identical to the local run"
    ;;
  paths)
    need_cluster
    tiny_config prep >prep.json
    cat >kids.json <<JSON
{"name": "kids", "base": {"sample_every": 200},
 "parents": {"campaign": "prep", "stress_ratio": 0.1, "outcome": "arrest"},
 "sweep": {"mu_s": [0.3], "stress_ratio": [0.3, 0.8], "pressure": [1e-4], "N": [120], "seeds": 2},
 "duration_tc": 400, "refinement": {"max_points": 0}, "executor": {"workers": 2}}
JSON
    for db in slurm local; do
      args=(--quiet)
      [ "$db" = slurm ] && args+=(--executor slurm --runs-per-task 2 --poll 1)
      for c in prep kids; do
        "$FA" campaign launch $c.json --db $db.sqlite "${args[@]}" >$c-$db.out 2>&1 || fail "$c on $db: $(tail -5 $c-$db.out)"
      done
      "$FA" query --db $db.sqlite --campaign kids --format csv | cut -d, -f2-8,10- >kids-$db.csv || fail "query $db"
    done
    diff kids-local.csv kids-slurm.csv >diff.txt || fail "Slurm and local children differ: $(head -20 diff.txt)"
    [ "$(wc -l <kids-slurm.csv)" -ge 3 ] || fail "no children: $(cat kids-slurm.csv)"
    head -1 kids-slurm.csv | grep -q ',parent$' || fail "no parent column: $(head -1 kids-slurm.csv)"
    tail -n +2 kids-slurm.csv | awk -F, '$NF == ""' | grep -q . && fail "a child without its parent: $(cat kids-slurm.csv)"
    tail -n +2 kids-slurm.csv | awk -F, '$7 != "done"' | grep -q . && fail "a child did not run: $(cat kids-slurm.csv)"
    ;;
  detached)
    need_cluster
    tiny_config detached >c.json
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --detach >launch.out 2>&1 || fail "launch --detach: $(cat launch.out)"
    grep -q "running in Slurm" launch.out || fail "launch --detach output: $(cat launch.out)"
    # Four tasks and a MaxArraySize of 3: two arrays.
    grep -Eq "4 running in Slurm \(jobs [0-9]+, [0-9]+\)" launch.out || fail "not split into two arrays: $(cat launch.out)"
    "$FA" campaign status --db s.sqlite >status.out 2>&1 || fail "status: $(cat status.out)"
    grep -q '^slurm: ' status.out || fail "status shows no Slurm counts: $(cat status.out)"
    for _ in $(seq 120); do
      "$FA" campaign sync --db s.sqlite --quiet >sync.out 2>&1 || fail "sync: $(cat sync.out)"
      grep -q "runs done" sync.out && break
      sleep 1
    done
    grep -q "runs done, 0 failed" sync.out || fail "not complete after 120 syncs: $(cat sync.out)"
    # Once more changes nothing.
    results s.sqlite >before.csv
    "$FA" campaign sync --db s.sqlite --quiet >sync2.out 2>&1 || fail "a repeated sync: $(cat sync2.out)"
    results s.sqlite >after.csv
    cmp -s before.csv after.csv || fail "a repeated sync changed the results"
    same_as_local c.json s.sqlite
    ;;
  time-limit)
    need_cluster
    # One flowing run of about 90 s; each task may run 60 s and is told to stop 20 s before that
    # (Slurm sends the warning up to a minute early, so the cut comes between 0 and 40 s in).
    cat >c.json <<'JSON'
{"name": "long", "base": {"start": {"kind": "random", "phi": 0.1}, "sample_every": 500, "checkpoint_every_seconds": 5},
 "sweep": {"mu_s": [0.3], "stress_ratio": [0.5], "pressure": [1e-4], "N": [120], "seeds": 1},
 "duration_tc": 180000, "refinement": {"max_points": 0}, "executor": {"workers": 1}}
JSON
    "$FA" campaign launch c.json --db local.sqlite --quiet >local.out 2>&1 &
    local_pid=$!
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --time 1 --term-before 20 --poll 2 --quiet \
      >launch.out 2>&1 || fail "launch: $(tail -5 launch.out)"
    wait $local_pid || fail "local run: $(cat local.out)"
    cat s.sqlite.runs/slurm/logs/*.out >tasks.log
    grep -q ': interrupted' tasks.log || fail "the run was never cut by its time limit: $(cat tasks.log)"
    grep -q ': finished' tasks.log || fail "the run never finished: $(cat tasks.log)"
    results local.sqlite >local.csv
    results s.sqlite >slurm.csv
    diff local.csv slurm.csv >diff.txt || fail "the resumed run differs from the uninterrupted one: $(cat diff.txt)"
    # Cuts by the time limit are not failures: they use up none of the run's attempts.
    attempts=$("$FA" query --db s.sqlite --sql "SELECT attempts FROM runs" --format csv | tail -1)
    [ "$attempts" = 1 ] || fail "the cuts counted as attempts: $attempts"
    ;;
  failed-task)
    need_cluster
    tiny_config failing 2 >c.json
    cat >broken-worker.sh <<'SH'
#!/bin/sh
echo "simulated failure: node lost its scratch disk" >&2
exit 1
SH
    chmod +x broken-worker.sh
    "$FA" campaign launch c.json --db s.sqlite --executor slurm --worker-program ./broken-worker.sh --poll 1 --quiet \
      >launch.out 2>&1 || fail "launch: $(tail -5 launch.out)"
    grep -q "0 runs done, 4 failed" launch.out || fail "launch output: $(cat launch.out)"
    "$FA" query --db s.sqlite --sql "SELECT status, attempts, error FROM runs" --format csv >runs.csv || fail "query"
    [ "$(grep -c '^failed,2,' runs.csv)" = 4 ] || fail "runs not failed after 2 attempts: $(cat runs.csv)"
    grep -q 'ended FAILED (exit code 1:0) before the run finished; its log: simulated failure: node lost its scratch disk' \
      runs.csv || fail "no reason from the task's log: $(cat runs.csv)"
    ;;
  bad-input)
    tiny_config bad >c.json
    check() {  # check EXPECTED_TEXT ARGS...: one line on stderr, exit 2, no database
      local expected=$1; shift
      "$FA" "$@" >out.txt 2>err.txt
      local rc=$?
      [ $rc = 2 ] || fail "'$*' exited $rc, not 2: $(cat err.txt)"
      [ "$(wc -l <err.txt)" = 1 ] || fail "'$*': not one line: $(cat err.txt)"
      grep -qF -- "$expected" err.txt || fail "'$*': '$(cat err.txt)' does not name $expected"
    }
    check "--time 'soon'" campaign launch c.json --db bad.sqlite --executor slurm --time soon
    check "--term-before 120 s is not less than --time '2' (120 s)" campaign launch c.json --db bad.sqlite \
      --executor slurm --time 2
    [ -e bad.sqlite ] && fail "a refused launch created the database"
    check "--detach needs --executor slurm" campaign launch c.json --db bad.sqlite --detach
    check "--executor" campaign launch c.json --db bad.sqlite --executor pbs
    check "--runs-per-task" campaign launch c.json --db bad.sqlite --executor slurm --runs-per-task 0
    "$FA" campaign launch c.json --db local.sqlite --quiet >/dev/null 2>&1 || fail "local campaign"
    check "not a Slurm campaign" campaign sync --db local.sqlite
    check "no such database" campaign sync --db missing.sqlite
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS ($CASE)"

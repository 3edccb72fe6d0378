#!/usr/bin/env bash
# Regenerate the LAMMPS reference data for the flowarrest round-off parity test:
#   in.make_config -> data.parity   (dense, sheared, polydisperse triclinic packing)
#   in.parity      -> dump.parity   (NVE run, full-precision dumps at steps 0 and 200)
# Usage: ./make_reference.sh        (LMP=/path/to/lmp to override the executable)
set -euo pipefail
cd "$(dirname "$0")"

LMP="${LMP:-lmp}"
SEED=4928171

run_lmp() {  # run_lmp <input> <log> [extra args...]
  local in="$1" log="$2"; shift 2
  if ! "$LMP" -in "$in" -log "$log" -screen none "$@"; then
    echo "make_reference: $LMP -in $in failed; tail of $log:" >&2
    tail -n 20 "$log" >&2 || true
    exit 1
  fi
}

rm -f data.parity dump.parity
run_lmp in.make_config log.make_config -var seed "$SEED"
run_lmp in.parity log.parity

# one-line summary (taken from the logs before they are deleted)
version=$(head -n 1 log.parity)
final=$(grep '^FINAL ' log.make_config | sed 's/^FINAL //')
read -r _ _ ke0 _ p0 _ z0 < <(awk '$1=="Step"{f=1;next} f&&$1==0{print;exit}' log.parity)
read -r _ _ ke1 _ p1 _ z1 < <(awk '$1=="Step"{f=1;next} f&&$1==200{print;exit}' log.parity)
nsnap=$(grep -c '^ITEM: TIMESTEP' dump.parity)

rm -f log.make_config log.parity log.lammps restart.* *.restart

echo "make_reference: ${version}; ${final}; snapshots=${nsnap}; step0 ke=${ke0} press=${p0} z=${z0}; step200 ke=${ke1} press=${p1} z=${z1}; data.parity $(wc -c < data.parity) B, dump.parity $(wc -c < dump.parity) B"

#!/usr/bin/env bash
# Regenerate log.crosscheck, the small real LAMMPS log the analyze-lammps tests read:
#   flowarrest start crosscheck.json -> the run's random start as a data file (not kept)
#   lmp -in ../../bench/lammps/in.crosscheck -> log.crosscheck, with the parameters of
#   crosscheck.json (contact law, time step, skin, cell mass, pressure, stress ratio, steps)
# Usage: tests/lammps/make_crosscheck_log.sh FLOWARREST   (LMP=/path/to/lmp to override lmp)
set -euo pipefail
[[ $# -eq 1 && -x "$1" ]] || { echo "usage: $0 FLOWARREST_EXECUTABLE" >&2; exit 2; }
FA=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
LMP="${LMP:-lmp}"
HERE=$(cd "$(dirname "$0")" && pwd)
THERMO_EVERY=250   # 5 t_c: a small log that still resolves the arrest

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$FA" start "$HERE/crosscheck.json" --out "$work/start.data" > /dev/null
vars=$("$FA" run "$HERE/crosscheck.json" --print-config | jq -r --arg thermo "$THERMO_EVERY" '
  (3.141592653589793 / ((2 * .contact.k_n - .contact.nu_n * .contact.nu_n / 4) | sqrt)) as $tc |
  "-var data start.data -var kn \(.contact.k_n) -var kt \(.contact.k_t)",
  "-var gamma_n \(.contact.nu_n) -var gamma_t \(.contact.nu_t) -var mu \(.contact.mu_s)",
  "-var dt \(.dt_tc * $tc) -var skin \(.skin) -var pressure \(.protocol.pressure)",
  "-var ratio \(.protocol.stress_ratio) -var pdamp \(.protocol.cell_mass | sqrt)",
  "-var steps \(.steps) -var thermo_every \($thermo)"' | tr '\n' ' ')
# Run in the scratch directory with relative paths, so the log names no path of this machine.
cp "$HERE/../../bench/lammps/in.crosscheck" "$work/in.crosscheck"
# shellcheck disable=SC2086  # vars is a list of words
(cd "$work" && OMP_NUM_THREADS=1 "$LMP" -in in.crosscheck -log log.crosscheck -screen none -nocite $vars)
mv "$work/log.crosscheck" "$HERE/log.crosscheck"
echo "make_crosscheck_log: $(head -n 1 "$HERE/log.crosscheck"); $(grep -c '^ *[0-9]' "$HERE/log.crosscheck") numeric lines; $(wc -c < "$HERE/log.crosscheck") B"

#!/usr/bin/env bash
# Physics validation (README.md, "Validation"): installs what is missing, builds, runs the
# validation campaigns and the LAMMPS cross-check, and writes their reports under
# reports/validation/. Hours of work on a workstation, so it is not part of the test suite.
#
#   scripts/validation.sh [STEP ...]
#
# Steps, in this order by default:
#   main         configs/validation.json: five mu_s, tau_a/p_a from 0 to 0.6 refined, 3 seeds;
#                then configs/flowing-states.json: its mu_s = 0 and 0.3 grids again (shared
#                runs, run once) with tau_a/p_a 0.45, 0.5 and 0.55 added for the flow fits
#   sensitivity  configs/sensitivity/*.json: at mu_s = 0.3 contact_velocity, cell mass, p_a
#                and N, each against the same baseline; the flowing states as LAMMPS runs
#                them; at mu_s = 0 the run length, and p_a at jamming (tau_a = 0)
#   lammps       bench/lammps_crosscheck.sh: the same stress-controlled runs in LAMMPS, with
#                flowarrest under LAMMPS's barostat pressure, under its own default, and
#                with every diagonal of the cell free
#   report       the reports, from the database as it stands
#   dump         the database as SQL text into reports/validation/data/validation.sql (one row a
#                line, diffable), to commit: what the reports are rebuilt from
#
# Not run by default:
#   paper-size   configs/paper-size/*.json: the paper's N = 10^4 at p_a = 1e-4, mu_s = 0.3 with
#                both contact velocities and mu_s = 0, refined by the likelihood design; tens
#                of core-hours, so it is run on its own and resumed across sessions
#   paths        configs/paths/campaign-*.json: arrested packings prepared from the dilute gas
#                at mu_s = 0 and 0.3 (N = 2000), loaded from rest (mu_start; at mu_s = 0 also
#                for 4.5 10^4 t_c), and flowing and arrested states reversed
#                (docs/protocol-paths.md); about an hour on two cores
#   restore      the database from reports/validation/data/validation.sql, when it does not
#                exist yet: `scripts/validation.sh restore report` rebuilds every report from
#                what the repository holds, without a simulation, and `restore main ...`
#                continues the campaigns where the dump left them
#
# Every campaign goes into one database (default out/validation/validation.sqlite; set
# VALIDATION_DB to move it), so a run shared by two campaigns is run once, and a step that is
# stopped (Ctrl-C) continues where it stopped when it is run again.
set -euo pipefail

usage() { sed -n '2,36p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(main sensitivity lammps report dump)
for step in "${steps[@]}"; do
  case "$step" in
    restore | main | sensitivity | paper-size | paths | lammps | report | dump) ;;
    -h | --help) usage; exit 0 ;;
    *) echo "error: unknown step '$step' (restore, main, sensitivity, paper-size, paths, lammps, report, dump; see --help)" >&2; exit 2 ;;
  esac
done

source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
FLOWARREST="$BUILD_DIR/flowarrest"
DB="${VALIDATION_DB:-$ROOT_DIR/out/validation/validation.sqlite}"
REPORTS="$ROOT_DIR/reports/validation"
REFERENCE="$ROOT_DIR/configs/paper_values.json"
DUMP="$REPORTS/data/validation.sql"
# The reports name their database; relative to the checkout (the script runs from its root),
# so that a committed report carries no path of the machine that wrote it.
REPORT_DB="${DB#"$ROOT_DIR"/}"
cd "$ROOT_DIR"
SENSITIVITY=(baseline contact-velocity-peculiar cell-mass-light pressure frictionless-short frictionless-long
  frictionless-jamming-pressure flowing-as-lammps system-size)

launch() {  # launch CONFIG: plans the campaign, or continues it with every done run reused
  echo "==> flowarrest campaign launch ${1#"$ROOT_DIR"/} --db $DB"
  "$FLOWARREST" campaign launch "$1" --db "$DB"
}

step_main() {
  launch "$ROOT_DIR/configs/validation.json"
  launch "$ROOT_DIR/configs/flowing-states.json"
}

step_sensitivity() {
  local study
  for study in "${SENSITIVITY[@]}"; do launch "$ROOT_DIR/configs/sensitivity/$study.json"; done
}

# flowarrest under LAMMPS's own barostat pressure (spins counted in its kinetic tensor), the
# like-for-like comparison; under flowarrest's default drive stress; and, for the arrested
# states' residual normal-stress differences, with every diagonal free. The LAMMPS runs are
# shared.
crosscheck() {  # crosscheck REPORT OPTION...: one bench/lammps_crosscheck.sh report
  local out=$1
  shift
  "$ROOT_DIR/bench/lammps_crosscheck.sh" --flowarrest "$FLOWARREST" "$@" --out "$REPORTS/$out"
}

PAPER_SIZE=(mu-s-0.3-full mu-s-0.3-peculiar mu-s-0)
step_paper_size() {
  local study
  for study in "${PAPER_SIZE[@]}"; do launch "$ROOT_DIR/configs/paper-size/$study.json"; done
}

# The protocol paths study (docs/protocol-paths.md): arrested packings prepared from the dilute
# gas, loaded from rest (mu_start), and flowing and arrested states reversed.
PATHS=(prepare-arrested start-up start-up-frictionless-long reversal-of-flow reversal-of-arrest)
step_paths() {
  local study
  for study in "${PATHS[@]}"; do launch "$ROOT_DIR/configs/paths/campaign-$study.json"; done
}

step_lammps() {
  apt_install lammps jq
  crosscheck lammps_crosscheck.md --drive-stress contact+kinetic+rotational
  crosscheck lammps_crosscheck_default_drive.md --drive-stress contact+kinetic
  crosscheck lammps_crosscheck_cell_dof_all.md --cell-dof all --ratios 0.25
}

SKIPPED=()
# critical OUT CAMPAIGN...: the critical values of one or more campaigns, one table. A study
# whose campaigns have not been run yet is skipped (and named at the end), not fatal, so that
# the reports of the others are still written.
critical() {
  local out=$1 args=() name
  shift
  for name in "$@"; do args+=(--campaign "$name"); done
  report_or_skip "$out" critical "${args[@]}"
}

# compare OUT CAMPAIGN: the campaign's values and flowing-state exponents against the paper's;
# skipped like critical.
compare() { report_or_skip "$1" compare --campaign "$2" --reference "$REFERENCE"; }

report_or_skip() {  # report_or_skip OUT SUBCOMMAND ARG...: flowarrest report SUBCOMMAND into OUT
  local out=$1 subcommand=$2
  shift 2
  if "$FLOWARREST" report "$subcommand" --db "$REPORT_DB" "$@" --out "$out"; then
    echo "$out"
  else
    SKIPPED+=("${out#"$ROOT_DIR"/}")
  fi
}

step_report() {
  mkdir -p "$REPORTS/sensitivity"
  "$FLOWARREST" report all --db "$REPORT_DB" --campaign validation --reference "$REFERENCE" --out "$REPORTS/main"
  # At mu_s = 0 the flowing states' runs (1.5 10^4 t_c) leave mu_c and phi_c unbracketed;
  # alpha and beta take them from the 4.5 10^4 t_c runs once those have run.
  local long=()
  if "$FLOWARREST" report critical --db "$REPORT_DB" --campaign sensitivity-frictionless-long >/dev/null 2>&1; then
    long=(--critical-from sensitivity-frictionless-long)
  fi
  "$FLOWARREST" report all --db "$REPORT_DB" --campaign flowing-states --reference "$REFERENCE" "${long[@]}" \
    --out "$REPORTS/flowing"
  critical "$REPORTS/sensitivity/contact_velocity.md" sensitivity-baseline sensitivity-contact-velocity-peculiar
  critical "$REPORTS/sensitivity/cell_mass.md" sensitivity-baseline sensitivity-cell-mass-light
  critical "$REPORTS/sensitivity/pressure.md" sensitivity-pressure
  critical "$REPORTS/sensitivity/system_size.md" sensitivity-system-size
  critical "$REPORTS/sensitivity/run_length.md" sensitivity-frictionless-short sensitivity-frictionless-long
  critical "$REPORTS/sensitivity/frictionless_jamming_pressure.md" sensitivity-frictionless-jamming-pressure
  compare "$REPORTS/sensitivity/flowing_as_lammps.md" sensitivity-flowing-as-lammps
  # The verdicts of reports/validation/README.md's last column: each study against the paper.
  compare "$REPORTS/sensitivity/contact_velocity_vs_paper.md" sensitivity-contact-velocity-peculiar
  compare "$REPORTS/sensitivity/pressure_vs_paper.md" sensitivity-pressure
  compare "$REPORTS/sensitivity/system_size_vs_paper.md" sensitivity-system-size
  compare "$REPORTS/sensitivity/run_length_vs_paper.md" sensitivity-frictionless-long
  compare "$REPORTS/sensitivity/frictionless_jamming_pressure_vs_paper.md" sensitivity-frictionless-jamming-pressure
  report_paper_size
  report_paths
}

# The protocol paths' tables and figures (the paths step) beside the reading in
# reports/validation/paths/README.md: a^c/Z per path, the transients after reversals, and
# mu_start (loaded from rest) beside mu_stop (from the dilute gas, the same t_max).
report_paths() {
  has_values paths-start-up || return 0
  local out="$REPORTS/paths" args=(--path dilute=validation --path start-up=paths-start-up) name
  for name in reversal-of-flow reversal-of-arrest; do
    has_values "paths-$name" || continue
    args+=(--path "$name=paths-$name" --reversal "paths-$name")
  done
  args+=(--stop validation --start paths-start-up)
  # At mu_s = 0, 1.5 10^4 t_c leaves both unbracketed: the 4.5 10^4 t_c pair as well.
  if has_values paths-start-up-frictionless-long && has_values sensitivity-frictionless-long; then
    args+=(--path start-up-long=paths-start-up-frictionless-long)
    args+=(--stop sensitivity-frictionless-long --start paths-start-up-frictionless-long)
  fi
  mkdir -p "$out"
  "$FLOWARREST" report paths --db "$REPORT_DB" "${args[@]}" --out "$out"
  critical "$out/critical.md" paths-start-up paths-start-up-frictionless-long
}

has_values() { "$FLOWARREST" report critical --db "$REPORT_DB" --campaign "$1" >/dev/null 2>&1; }

# The paper-size campaigns' reports, once they have critical values (the paper-size step):
# each campaign's whole report, the table at N = 10^4 against the paper, and mu_c and phi_c
# against N with the smaller systems' studies, per contact velocity.
report_paper_size() {
  local out="$REPORTS/paper-size" name velocity campaigns=()
  for name in paper-size-mu-s-0.3-full paper-size-mu-s-0.3-peculiar paper-size-mu-s-0; do
    has_values "$name" || continue
    campaigns+=("$name")
    mkdir -p "$out"
    "$FLOWARREST" report all --db "$REPORT_DB" --campaign "$name" --reference "$REFERENCE" --out "$out/${name#paper-size-}"
    compare "$out/${name#paper-size-}_vs_paper.md" "$name"
  done
  [ ${#campaigns[@]} -gt 0 ] || return 0
  critical "$out/critical.md" "${campaigns[@]}"
  for velocity in full peculiar; do
    name=paper-size-mu-s-0.3-$velocity
    has_values "$name" || continue
    local sizes=(--campaign "$name")
    # The smaller N: the system-size study (full contact velocity: 500, 2000, 8000), and the
    # contact-velocity study for peculiar (2000).
    if [ "$velocity" = full ]; then sizes+=(--campaign sensitivity-system-size); else
      sizes+=(--campaign sensitivity-contact-velocity-peculiar); fi
    if ! "$FLOWARREST" report finite-size --db "$REPORT_DB" "${sizes[@]}" --mu-s 0.3 --pressure 1e-4 \
      --out "$out/finite_size_$velocity.md" --figures "$out/figures_$velocity"; then
      SKIPPED+=("${out#"$ROOT_DIR"/}/finite_size_$velocity.md")
    fi
  done
}

step_restore() {
  if [ -e "$DB" ]; then
    echo "==> ${DB#"$ROOT_DIR"/} exists: kept as it is, not restored from ${DUMP#"$ROOT_DIR"/}"
  elif [ -f "$DUMP" ]; then
    "$FLOWARREST" campaign restore "$DUMP" --db "$DB"
  else
    echo "error: ${DUMP#"$ROOT_DIR"/}: no dump to restore (run the campaigns and the dump step)" >&2
    exit 2
  fi
}

step_dump() {
  mkdir -p "$(dirname "$DUMP")"
  "$FLOWARREST" campaign dump --db "$DB" --out "$DUMP"
  echo "${DUMP#"$ROOT_DIR"/}"
}

mkdir -p "$(dirname "$DB")"
for step in "${steps[@]}"; do "step_${step//-/_}"; done
if [ ${#SKIPPED[@]} -gt 0 ]; then
  echo "error: not written, their campaigns not run yet (run the sensitivity step): ${SKIPPED[*]}" >&2
  exit 1
fi

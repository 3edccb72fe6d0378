#!/usr/bin/env bash
# Cross-check of flowarrest against LAMMPS on the paper's stress-controlled protocol: the same
# runs, from the same initial data files, in both codes, judged by the same rules, compared
# within their statistical errors. See bench/README.md.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: bench/lammps_crosscheck.sh [options]

Runs the same stress-controlled runs in flowarrest and in LAMMPS and compares their outcomes
and steady states. For each seed:
  1. `flowarrest start` writes the seed's random dilute start (the validation campaign's:
     N spheres at phi 0.1, at rest) as a LAMMPS data file;
  2. for each stress ratio, flowarrest runs from that file with contact_velocity "peculiar"
     (what stock LAMMPS does under a barostat) and the --drive-stress given (by default
     LAMMPS's own), and LAMMPS runs bench/lammps/in.crosscheck
     from the same file (fix nph/sphere x y z couple xyz + xy xz yz, nreset 1, pchain 0,
     ptemp 1, flip yes; pair gran/hooke/history), with flowarrest's contact parameters,
     time step, skin and cell mass;
  3. `flowarrest analyze-lammps` judges the LAMMPS log with the flowarrest run's own config,
     so both codes' outcomes and steady-state means come from the same detector and the same
     averaging.
Then, per stress ratio, it prints a Markdown report (and writes it to --out): the number of
arrested seeds in each code, the seed means of phi, mu and Z with their standard errors, the
difference LAMMPS - flowarrest and its z-score, and a verdict.

Rule (also stated in the report):
  outcome: the codes agree when the same number of seeds arrested in each (chaotic
           trajectories from the same start need not arrest alike seed by seed; the per-seed
           outcomes are listed too);
  values:  phi, mu and Z agree when |z| <= 2, z = (LAMMPS - flowarrest) / sqrt(se_L^2 +
           se_f^2), with se the standard error of the seed means (with one seed, that run's
           block-averaging error);
  verdict: "agree" when the outcome and all three values agree, else "disagree".

Options:
  --N N                 spheres (default 2000)
  --pressure X          applied pressure p_a (default 1e-4)
  --mu-s X              friction coefficient (default 0.3)
  --ratios "R1 R2 ..."  stress ratios tau_a/p_a (default "0.25 0.55": one arresting, one
                        flowing at mu_s = 0.3)
  --seeds "S1 S2 ..."   seeds of the random starts (default "1 2 3")
  --duration T          run length in t_c (default: duration_tc of configs/validation.json,
                        15000); flowarrest stops an arrested run once arrest is confirmed,
                        LAMMPS always runs T, and its log is judged as if it had stopped too
  --sample-every S      flowarrest's steps between samples (default: base.sample_every of
                        configs/validation.json, 500)
  --thermo-every S      LAMMPS's steps between thermo rows (default 100, 2 t_c: the strain
                        rate is a finite difference over this interval)
  --drive-stress MODE   flowarrest's protocol.drive_stress (default
                        "contact+kinetic+rotational": LAMMPS fix nph/sphere's pressure, whose
                        kinetic tensor adds the spins' sum I w w; "contact+kinetic" is
                        flowarrest's default, "contact" the contact stress alone)
  --cell-dof DOF        flowarrest's protocol.cell_dof (default "volume+shear": one
                        isotropic dilation, as LAMMPS's couple xyz; "all" frees each diagonal)
  --jobs J              runs at a time (default 1)
  --lmp PATH            LAMMPS executable (default $LMP, else lmp)
  --flowarrest PATH     flowarrest executable (default $FLOWARREST, else
                        build/flowarrest next to bench/)
  --data-dir DIR        per-run outputs, reused when their inputs are unchanged (default
                        bench/data/crosscheck)
  --out FILE            the Markdown report (default reports/validation/lammps_crosscheck.md)
  --rerun               run everything again, cached or not
  -h, --help            this help
EOF
}

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(dirname "$HERE")
VALIDATION="$ROOT/configs/validation.json"

N=2000
PRESSURE=1e-4
MU_S=0.3
RATIOS="0.25 0.55"
SEEDS="1 2 3"
DURATION=
SAMPLE_EVERY=
THERMO_EVERY=100
JOBS=1
DRIVE_STRESS=contact+kinetic+rotational
CELL_DOF=volume+shear
LMP_BIN="${LMP:-lmp}"
FA_BIN="${FLOWARREST:-$ROOT/build/flowarrest}"
DATA_DIR="$HERE/data/crosscheck"
OUT="$ROOT/reports/validation/lammps_crosscheck.md"
RERUN=0

die() { echo "lammps_crosscheck: $*" >&2; exit 2; }
need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value (see --help)"; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --N) need_value "$@"; N="$2"; shift 2 ;;
    --pressure) need_value "$@"; PRESSURE="$2"; shift 2 ;;
    --mu-s) need_value "$@"; MU_S="$2"; shift 2 ;;
    --ratios) need_value "$@"; RATIOS="$2"; shift 2 ;;
    --seeds) need_value "$@"; SEEDS="$2"; shift 2 ;;
    --duration) need_value "$@"; DURATION="$2"; shift 2 ;;
    --sample-every) need_value "$@"; SAMPLE_EVERY="$2"; shift 2 ;;
    --thermo-every) need_value "$@"; THERMO_EVERY="$2"; shift 2 ;;
    --jobs) need_value "$@"; JOBS="$2"; shift 2 ;;
    --drive-stress) need_value "$@"; DRIVE_STRESS="$2"; shift 2 ;;
    --cell-dof) need_value "$@"; CELL_DOF="$2"; shift 2 ;;
    --lmp) need_value "$@"; LMP_BIN="$2"; shift 2 ;;
    --flowarrest) need_value "$@"; FA_BIN="$2"; shift 2 ;;
    --data-dir) need_value "$@"; DATA_DIR="$2"; shift 2 ;;
    --out) need_value "$@"; OUT="$2"; shift 2 ;;
    --rerun) RERUN=1; shift ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

command -v jq >/dev/null 2>&1 || die "needs jq (Debian: apt-get install jq)"

# The validation campaign's run length and sampling, unless given.
validation_value() {  # validation_value jq-path fallback
  local v=
  [[ -f "$VALIDATION" ]] && v=$(jq -r "$1 // empty" "$VALIDATION" 2>/dev/null || true)
  echo "${v:-$2}"
}
[[ -n "$DURATION" ]] || DURATION=$(validation_value .duration_tc 15000)
[[ -n "$SAMPLE_EVERY" ]] || SAMPLE_EVERY=$(validation_value .base.sample_every 500)
START_PHI=$(validation_value .base.start.phi 0.1)

# ---- validate the arguments -----------------------------------------------------------
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }
is_number() { [[ "$1" =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]]; }
is_uint "$N" && (( N >= 100 )) || die "--N must be an integer >= 100 (got '$N')"
for v in PRESSURE MU_S DURATION; do
  is_number "${!v}" || die "--$(tr 'A-Z_' 'a-z-' <<<"$v") must be a non-negative number (got '${!v}')"
done
awk -v x="$DURATION" 'BEGIN{exit !(x > 0)}' || die "--duration must be > 0"
[[ -n "${RATIOS// /}" ]] || die "--ratios is empty"
for r in $RATIOS; do is_number "$r" || die "--ratios: '$r' is not a non-negative number"; done
[[ -n "${SEEDS// /}" ]] || die "--seeds is empty"
for s in $SEEDS; do is_uint "$s" && (( s >= 1 )) || die "--seeds: '$s' is not an integer >= 1"; done
case "$DRIVE_STRESS" in
  contact+kinetic+rotational | contact+kinetic | contact) ;;
  *) die "--drive-stress must be contact+kinetic+rotational, contact+kinetic or contact (got '$DRIVE_STRESS')" ;;
esac
case "$CELL_DOF" in
  volume+shear | all) ;;
  *) die "--cell-dof must be volume+shear or all (got '$CELL_DOF')" ;;
esac
for v in SAMPLE_EVERY THERMO_EVERY JOBS; do
  is_uint "${!v}" && (( ${!v} >= 1 )) || die "--$(tr 'A-Z_' 'a-z-' <<<"$v") must be an integer >= 1 (got '${!v}')"
done

command -v "$LMP_BIN" >/dev/null 2>&1 ||
  die "LAMMPS executable '$LMP_BIN' not found (Debian: apt-get install lammps; or --lmp PATH)"
LMP_BIN=$(command -v "$LMP_BIN")
[[ -x "$FA_BIN" ]] || die "flowarrest executable '$FA_BIN' not found; build it with
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j
or pass --flowarrest PATH"
FA_BIN="$(cd "$(dirname "$FA_BIN")" && pwd)/$(basename "$FA_BIN")"
mkdir -p "$DATA_DIR" "$(dirname "$OUT")"
DATA_DIR=$(cd "$DATA_DIR" && pwd)
INPUT="$HERE/lammps/in.crosscheck"

export OMP_NUM_THREADS=1

md5_of() { md5sum "$@" | awk '{print $1}' | md5sum | awk '{print $1}'; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.1f", b-a}'; }

FA_VERSION=$("$FA_BIN" --version)
LMP_VERSION=$("$LMP_BIN" -h 2>/dev/null | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -n 1)
LMP_VERSION=${LMP_VERSION:-$("$LMP_BIN" -h 2>/dev/null | head -n 3 | tr '\n' ' ')}

# The flowarrest run's config (.json), output and cache key.
FA_RUN="flowarrest-$DRIVE_STRESS"
[[ "$CELL_DOF" == volume+shear ]] || FA_RUN="$FA_RUN-cell-$CELL_DOF"

# ---- per-run inputs -------------------------------------------------------------------
seed_dir() { echo "$DATA_DIR/N$N-phi$START_PHI/seed$1"; }
run_dir() { echo "$(seed_dir "$1")/p$PRESSURE-mu$MU_S-ratio$2-t$DURATION"; }

# The seed's start, written by flowarrest (cached: it depends only on N, phi and the seed).
write_start() {  # write_start seed
  local dir; dir=$(seed_dir "$1")
  mkdir -p "$dir"
  cat > "$dir/start.json" <<EOF
{"N": $N, "seed": $1, "start": {"kind": "random", "phi": $START_PHI}}
EOF
  local key="start N=$N seed=$1 phi=$START_PHI $FA_VERSION"
  if [[ "$RERUN" == 0 && -f "$dir/start.data" && "$(cat "$dir/start.key" 2>/dev/null)" == "$key" ]]; then
    return
  fi
  "$FA_BIN" start "$dir/start.json" --out "$dir/start.data" > /dev/null ||
    die "flowarrest start failed for seed $1"
  echo "$key" > "$dir/start.key"
}

# The flowarrest config of one run (flowarrest.json, flowarrest's default drive stress): the
# LAMMPS run takes its parameters from it, and its log is judged under it. The flowarrest run
# itself uses a copy with --drive-stress, with its own output and key, so that the modes are
# cached side by side.
write_config() {  # write_config seed ratio
  local dir; dir=$(run_dir "$1" "$2")
  mkdir -p "$dir"
  cat > "$dir/flowarrest.json" <<EOF
{
  "start": {"kind": "data_file", "path": "../start.data"},
  "contact": {"mu_s": $MU_S, "contact_velocity": "peculiar"},
  "protocol": {"kind": "stress", "pressure": $PRESSURE, "stress_ratio": $2,
               "cell_dof": "volume+shear"},
  "duration_tc": $DURATION,
  "sample_every": $SAMPLE_EVERY
}
EOF
  jq --arg d "$DRIVE_STRESS" --arg c "$CELL_DOF" '.protocol.drive_stress = $d | .protocol.cell_dof = $c' \
    "$dir/flowarrest.json" > "$dir/$FA_RUN.json"
}

# LAMMPS -var arguments from the resolved flowarrest config (every default filled in), so
# that the two runs share contact law, time step, skin, cell mass and length.
lammps_vars() {  # lammps_vars dir
  local resolved
  resolved=$(cd "$1" && "$FA_BIN" run flowarrest.json --print-config) ||
    die "flowarrest rejects $1/flowarrest.json"
  jq -r --arg thermo "$THERMO_EVERY" '
    (3.141592653589793 / ((2 * .contact.k_n - .contact.nu_n * .contact.nu_n / 4) | sqrt)) as $tc |
    "-var data ../start.data",
    "-var kn \(.contact.k_n) -var kt \(.contact.k_t)",
    "-var gamma_n \(.contact.nu_n) -var gamma_t \(.contact.nu_t) -var mu \(.contact.mu_s)",
    "-var dt \(.dt_tc * $tc) -var skin \(.skin)",
    "-var pressure \(.protocol.pressure) -var ratio \(.protocol.stress_ratio)",
    "-var pdamp \(.protocol.cell_mass | sqrt)",
    "-var steps \(.steps) -var thermo_every \($thermo)"' <<<"$resolved" | tr '\n' ' '
}

# ---- the runs ---------------------------------------------------------------------------
# Each is cached under its run directory with a key of everything it depends on.
cached() {  # cached keyfile key output...
  local keyfile=$1 key=$2; shift 2
  [[ "$RERUN" == 0 && "$(cat "$keyfile" 2>/dev/null)" == "$key" ]] || return 1
  for f in "$@"; do [[ -e "$f" ]] || return 1; done
}

run_flowarrest() {  # run_flowarrest seed ratio
  local dir; dir=$(run_dir "$1" "$2")
  local key; key="flowarrest $FA_VERSION config=$(md5_of "$dir/$FA_RUN.json") start=$(md5_of "$(seed_dir "$1")/start.data")"
  if cached "$dir/$FA_RUN.key" "$key" "$dir/$FA_RUN/summary.json"; then
    echo "  seed $1 ratio $2: flowarrest cached"
    return
  fi
  rm -f "$dir/$FA_RUN.key"
  local t0; t0=$(now)
  # Status 1 is a run whose dynamics failed: still a result (its summary says why).
  local status=0
  (cd "$dir" && "$FA_BIN" run "$FA_RUN.json" --out "$FA_RUN" --force --quiet > "$FA_RUN.out" 2>&1) || status=$?
  if [[ "$status" != 0 && "$status" != 1 ]] || [[ ! -f "$dir/$FA_RUN/summary.json" ]]; then
    echo "lammps_crosscheck: flowarrest failed (status $status) in $dir:" >&2
    tail -n 5 "$dir/$FA_RUN.out" >&2
    return 1
  fi
  echo "$key" > "$dir/$FA_RUN.key"
  echo "  seed $1 ratio $2: flowarrest $(jq -r .outcome "$dir/$FA_RUN/summary.json") in $(elapsed "$t0" "$(now)") s"
}

run_lammps() {  # run_lammps seed ratio
  local dir; dir=$(run_dir "$1" "$2")
  local vars; vars=$(lammps_vars "$dir")
  local key; key="lammps $LMP_VERSION input=$(md5_of "$INPUT") vars=$vars start=$(md5_of "$(seed_dir "$1")/start.data")"
  if cached "$dir/lammps.key" "$key" "$dir/lammps.log"; then
    echo "  seed $1 ratio $2: LAMMPS cached"
    return
  fi
  rm -f "$dir/lammps.key" "$dir/lammps.log"
  local t0; t0=$(now)
  # shellcheck disable=SC2086  # vars is a list of words
  if ! (cd "$dir" && "$LMP_BIN" -in "$INPUT" -log lammps.log.partial -screen none -nocite $vars); then
    echo "lammps_crosscheck: LAMMPS failed in $dir; last lines of lammps.log.partial:" >&2
    tail -n 5 "$dir/lammps.log.partial" >&2
    return 1
  fi
  mv "$dir/lammps.log.partial" "$dir/lammps.log"
  echo "$key" > "$dir/lammps.key"
  echo "  seed $1 ratio $2: LAMMPS done in $(elapsed "$t0" "$(now)") s"
}

analyze_lammps() {  # analyze_lammps seed ratio
  local dir; dir=$(run_dir "$1" "$2")
  (cd "$dir" && "$FA_BIN" analyze-lammps lammps.log --config flowarrest.json --out lammps.json > lammps.out) ||
    die "analyze-lammps failed in $dir (see above)"
}

echo "lammps_crosscheck: N = $N, p_a = $PRESSURE, mu_s = $MU_S, tau_a/p_a in [$RATIOS], seeds [$SEEDS], $DURATION t_c, drive_stress $DRIVE_STRESS, cell_dof $CELL_DOF"
echo "  $FA_VERSION ($FA_BIN); LAMMPS $LMP_VERSION ($LMP_BIN)"
echo "  runs under $DATA_DIR; load average: $(cut -d ' ' -f 1-3 /proc/loadavg 2>/dev/null || echo unknown)"

for s in $SEEDS; do
  write_start "$s"
  for r in $RATIOS; do write_config "$s" "$r"; done
done

# LAMMPS runs first: they are the longest (they never stop at an arrest).
TASKS=()
for s in $SEEDS; do for r in $RATIOS; do TASKS+=("run_lammps $s $r"); done; done
for s in $SEEDS; do for r in $RATIOS; do TASKS+=("run_flowarrest $s $r"); done; done
FAILED=0
running=0
for task in "${TASKS[@]}"; do
  if (( running >= JOBS )); then
    wait -n || FAILED=1
    running=$((running - 1))
  fi
  $task &
  running=$((running + 1))
done
while (( running > 0 )); do
  wait -n || FAILED=1
  running=$((running - 1))
done
[[ "$FAILED" == 0 ]] || { echo "lammps_crosscheck: some runs failed (see above)" >&2; exit 1; }

for s in $SEEDS; do for r in $RATIOS; do analyze_lammps "$s" "$r"; done; done

# ---- the comparison ---------------------------------------------------------------------
# One line per run: ratio seed code outcome t_arrest phi phi_err mu mu_err Z Z_err wall
run_line() {  # run_line seed ratio code
  local dir; dir=$(run_dir "$1" "$2")
  local json wall
  if [[ "$3" == flowarrest ]]; then
    json="$dir/$FA_RUN/summary.json"
    wall=$(jq -r '.wall_seconds' "$json")
  else
    json="$dir/lammps.json"
    wall=$(sed -n 's/^Loop time of \([^ ]*\) .*/\1/p' "$dir/lammps.log" | awk '{s+=$1} END{print s}')
  fi
  jq -r --arg r "$2" --arg s "$1" --arg c "$3" --arg w "$wall" '
    [$r, $s, $c, .outcome, (.t_arrest_tc // "-"),
     .steady_state.means.phi.mean, .steady_state.means.phi.error,
     .steady_state.means.mu.mean, .steady_state.means.mu.error,
     .steady_state.means.Z.mean, .steady_state.means.Z.error, $w] | map(tostring) | join(" ")' "$json"
}

RUNS=$(for r in $RATIOS; do for s in $SEEDS; do
  run_line "$s" "$r" flowarrest
  run_line "$s" "$r" lammps
done; done)

REPORT=$(awk -v ratios="$RATIOS" -v nseeds="$(wc -w <<<"$SEEDS")" '
  function fmt(m, e) { return sprintf("%.5g ± %.2g", m, e) }
  {
    r = $1; c = $3; k = r SUBSEP c
    n[k]++; if ($4 == "arrest") arrested[k]++
    outcome[r, $2, c] = $4; t_arrest[r, $2, c] = $5; wall[r, $2, c] = $12
    for (q = 0; q < 3; q++) {
      m = $(6 + 2 * q); e = $(7 + 2 * q)
      sum[k, q] += m; sum2[k, q] += m * m; last_err[k, q] = e
      value[r, $2, c, q] = fmt(m, e)
    }
    if (c == "flowarrest") seeds[r] = seeds[r] (seeds[r] == "" ? "" : " ") $2
  }
  END {
    name[0] = "phi"; name[1] = "mu"; name[2] = "Z"
    nr = split(ratios, R, " ")
    for (i = 1; i <= nr; i++) {
      r = R[i]
      for (cc = 0; cc < 2; cc++) {
        c = cc == 0 ? "flowarrest" : "lammps"; k = r SUBSEP c
        for (q = 0; q < 3; q++) {
          mean[k, q] = sum[k, q] / n[k]
          if (n[k] > 1) {
            var = (sum2[k, q] - n[k] * mean[k, q] ^ 2) / (n[k] - 1); if (var < 0) var = 0
            se[k, q] = sqrt(var / n[k])
          } else se[k, q] = last_err[k, q]
        }
      }
    }
    print "| tau_a/p_a | seeds | arrested: flowarrest | arrested: LAMMPS | outcome | z(phi) | z(mu) | z(Z) | verdict |"
    print "|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= nr; i++) {
      r = R[i]; kf = r SUBSEP "flowarrest"; kl = r SUBSEP "lammps"
      same = (arrested[kf] + 0 == arrested[kl] + 0)
      ok = same; zs = ""
      for (q = 0; q < 3; q++) {
        d = mean[kl, q] - mean[kf, q]; s = sqrt(se[kl, q] ^ 2 + se[kf, q] ^ 2)
        if (s > 0) { z = d / s; zt = sprintf("%.2f", z); if (z > 2 || z < -2) ok = 0 }
        else if (d == 0) zt = "0"
        else { zt = "inf"; ok = 0 }
        zs = zs " | " zt
        diff[r, q] = d; zval[r, q] = zt
      }
      printf "| %s | %d | %d | %d | %s%s | %s |\n", r, n[kf], arrested[kf], arrested[kl],
             same ? "agree" : "disagree", zs, ok ? "**agree**" : "**disagree**"
    }
    print ""
    print "Seed means with standard errors, and LAMMPS - flowarrest:"
    print ""
    print "| tau_a/p_a | quantity | flowarrest | LAMMPS | LAMMPS - flowarrest | z |"
    print "|---|---|---|---|---|---|"
    for (i = 1; i <= nr; i++) {
      r = R[i]; kf = r SUBSEP "flowarrest"; kl = r SUBSEP "lammps"
      for (q = 0; q < 3; q++) {
        printf "| %s | %s | %s | %s | %.3g | %s |\n", r, name[q], fmt(mean[kf, q], se[kf, q]),
               fmt(mean[kl, q], se[kl, q]), diff[r, q], zval[r, q]
      }
    }
    print ""
    print "Every run (steady-state means with their block-averaging errors; wall: the step loop):"
    print ""
    print "| tau_a/p_a | seed | code | outcome | t_arrest (t_c) | phi | mu | Z | wall (s) |"
    print "|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= nr; i++) {
      r = R[i]; ns = split(seeds[r], S, " ")
      for (j = 1; j <= ns; j++) {
        for (cc = 0; cc < 2; cc++) {
          c = cc == 0 ? "flowarrest" : "lammps"
          t = t_arrest[r, S[j], c]; if (t != "-") t = sprintf("%.1f", t)
          printf "| %s | %s | %s | %s | %s | %s | %s | %s | %.0f |\n", r, S[j],
                 c == "lammps" ? "LAMMPS" : c, outcome[r, S[j], c], t,
                 value[r, S[j], c, 0], value[r, S[j], c, 1], value[r, S[j], c, 2], wall[r, S[j], c]
        }
      }
    }
  }' <<<"$RUNS")

drive_stress_words() {
  case "$DRIVE_STRESS" in
    contact+kinetic+rotational) echo "LAMMPS's barostat pressure, whose kinetic tensor from compute temp/sphere adds the spins' sum I w w to m v v" ;;
    contact+kinetic) echo "flowarrest's default: the contact stress and the kinetic stress m v v" ;;
    contact) echo "the contact stress alone" ;;
  esac
}

first_dir=$(run_dir "$(awk '{print $1}' <<<"$SEEDS")" "$(awk '{print $1}' <<<"$RATIOS")")
STEPS=$(cd "$first_dir" && "$FA_BIN" run "$FA_RUN.json" --print-config | jq -r .steps)
DOC=$(cat <<EOF
# flowarrest vs LAMMPS: the stress-controlled protocol

Written by \`bench/lammps_crosscheck.sh\` on $(date -u +%Y-%m-%d) with $FA_VERSION and LAMMPS
$LMP_VERSION.

N = $N spheres, p_a = $PRESSURE, mu_s = $MU_S, tau_a/p_a = $RATIOS, seeds $SEEDS, $DURATION t_c
($STEPS steps). Each seed's random dilute start (phi = $START_PHI, at
rest; the validation campaign's) is written once by \`flowarrest start\` as a LAMMPS data file,
and both codes run from that file: flowarrest with \`contact_velocity: "peculiar"\` and
\`drive_stress: "$DRIVE_STRESS"\` ($(drive_stress_words)) and \`cell_dof: "$CELL_DOF"\`, sampled every
$SAMPLE_EVERY steps; LAMMPS with \`bench/lammps/in.crosscheck\` (fix nph/sphere, x y z
couple xyz with xy xz yz free, nreset 1, pchain 0, ptemp 1, flip yes; pair gran/hooke/history),
thermo every $THERMO_EVERY steps. The LAMMPS log is judged by \`flowarrest analyze-lammps\`
with the flowarrest run's own config: the same outcome detector and steady-state averaging
(the strain rate from finite differences of the cell between thermo rows, Z from compute
contact/atom). flowarrest stops a run once its arrest is confirmed; LAMMPS runs the whole
length, and its log is judged only up to the same point.

Rule: the outcome agrees when the same number of seeds arrested in each code; phi, mu and Z
agree when |z| <= 2, with z = (LAMMPS - flowarrest) / sqrt(se_L^2 + se_f^2) and se the
standard error of the seed means (with one seed, that run's block-averaging error); the
verdict is "agree" when the outcome and all three values agree.

$REPORT
EOF
)

echo
echo "$DOC"
tmp="$OUT.tmp.$$"
printf '%s\n' "$DOC" > "$tmp"
mv "$tmp" "$OUT"
echo
echo "lammps_crosscheck: report written to $OUT"

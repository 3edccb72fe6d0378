#!/usr/bin/env bash
# Side-by-side speed benchmark: LAMMPS and flowarrest run the same dense granular system
# (same LAMMPS data file, contact law, time step, skin and step count) on one core each,
# alternately, and the timestep-loop throughput (particle-steps per second) is compared.
# See bench/README.md.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: bench/lammps_vs_flowarrest.sh [options]

Runs LAMMPS and flowarrest side by side on the same dense systems and prints the
timestep-loop throughput of each (particle-steps per second, median over repeats), their
ratio, and phi and Z of the system, as a plain table and as Markdown for bench/RESULTS.md.

For each N and case, one system is generated once with LAMMPS and cached as a LAMMPS data
file under bench/data/<case>-N<N>/ (generation is not timed); both codes read that file.

Cases:
  shear    fixed-volume simple shear (LAMMPS fix nve/sphere + fix deform xy erate, remap v;
           flowarrest protocol shear_rate) of a packing compressed to --phi (0.62)
  stress   stress control (LAMMPS fix nph/sphere, x y z couple xyz + xy xz yz, nreset 1,
           pchain 0, ptemp 1, flip yes; flowarrest protocol stress, cell_dof volume+shear) at
           pressure --pressure (1e-4) and tau/p = --stress-ratio (0.2), on a packing jammed
           under that same barostat (phi ~ 0.59, Z ~ 4)

Options:
  --sizes "N1 N2 ..."   system sizes (default "2000 10000 100000")
  --cases "C1 C2"       cases to run, from: shear stress (default "shear stress")
  --repeats R           timed runs per code and system, alternating (default 3)
  --steps S|auto        time steps per timed run (default auto: 1e8/N, clamped to
                        [1000, 20000], the same for both codes)
  --phi X               shear case: packing fraction (default 0.62)
  --shear-rate X        shear case: d(xy)/dt / ly (default 0.001)
  --pressure X          stress case: applied pressure (default 1e-4)
  --stress-ratio X      stress case: applied tau/p (default 0.2)
  --seed N              seed of the generated packings (default 1)
  --cpu C               pin every timed run of both codes to CPU C (taskset), so that both
                        run on the same core: on a shared or virtual machine the cores can
                        differ in speed by 20% and more (default: not pinned)
  --lmp PATH            LAMMPS executable (default $LMP, else lmp)
  --flowarrest PATH     flowarrest executable (default $FLOWARREST, else
                        build/flowarrest next to bench/)
  --data-dir DIR        cache of generated systems and run outputs (default bench/data)
  --regenerate          regenerate the systems even when cached
  --generate-only       build (or reuse) the systems, print their phi and Z, time nothing
  -h, --help            this help

Timing: LAMMPS's "Loop time" from its log and flowarrest's summary.json wall_seconds, both
the timestep loop only (set-up, reading the data file and output files excluded). The
process wall time of every run is printed too. OMP_NUM_THREADS=1; both run as one process.

With more than one size, each case ends with flowarrest's cost per particle-step across the
sizes measured in one process (build/bench/flowarrest_size_scaling, or $SIZE_SCALING): the
sizes' runs above are minutes apart, and a shared machine's speed drifts by 15 to 20% in
that time, so their ratio is less certain than the interleaved one. A second table repeats
the smallest size's packing along z to each larger size that is a multiple of it (CONFIG@1x1xK):
the same local structure and contacts, so what it costs more is the size alone.
EOF
}

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(dirname "$HERE")

SIZES="2000 10000 100000"
CASES="shear stress"
REPEATS=3
STEPS=auto
PHI=0.62
SHEAR_RATE=0.001
PRESSURE=1e-4
STRESS_RATIO=0.2
SEED=1
CPU=
LMP_BIN="${LMP:-lmp}"
FA_BIN="${FLOWARREST:-$ROOT/build/flowarrest}"
SCALING_BIN="${SIZE_SCALING:-$ROOT/build/bench/flowarrest_size_scaling}"
DATA_DIR="$HERE/data"
REGENERATE=0
GENERATE_ONLY=0

die() { echo "lammps_vs_flowarrest: $*" >&2; exit 2; }
need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value (see --help)"; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --sizes) need_value "$@"; SIZES="$2"; shift 2 ;;
    --cases) need_value "$@"; CASES="$2"; shift 2 ;;
    --repeats) need_value "$@"; REPEATS="$2"; shift 2 ;;
    --steps) need_value "$@"; STEPS="$2"; shift 2 ;;
    --phi) need_value "$@"; PHI="$2"; shift 2 ;;
    --shear-rate) need_value "$@"; SHEAR_RATE="$2"; shift 2 ;;
    --pressure) need_value "$@"; PRESSURE="$2"; shift 2 ;;
    --stress-ratio) need_value "$@"; STRESS_RATIO="$2"; shift 2 ;;
    --seed) need_value "$@"; SEED="$2"; shift 2 ;;
    --cpu) need_value "$@"; CPU="$2"; shift 2 ;;
    --lmp) need_value "$@"; LMP_BIN="$2"; shift 2 ;;
    --flowarrest) need_value "$@"; FA_BIN="$2"; shift 2 ;;
    --data-dir) need_value "$@"; DATA_DIR="$2"; shift 2 ;;
    --regenerate) REGENERATE=1; shift ;;
    --generate-only) GENERATE_ONLY=1; shift ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

# ---- validate the arguments -----------------------------------------------------------
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }
is_number() { [[ "$1" =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]]; }
[[ -n "${SIZES// /}" ]] || die "--sizes is empty"
for n in $SIZES; do
  is_uint "$n" && (( n >= 100 )) || die "--sizes: '$n' is not an integer >= 100"
done
[[ -n "${CASES// /}" ]] || die "--cases is empty"
for c in $CASES; do
  [[ "$c" == shear || "$c" == stress ]] || die "--cases: unknown case '$c' (shear, stress)"
done
is_uint "$REPEATS" && (( REPEATS >= 1 )) || die "--repeats must be an integer >= 1"
[[ "$STEPS" == auto ]] || { is_uint "$STEPS" && (( STEPS >= 1 )); } ||
  die "--steps must be 'auto' or an integer >= 1"
is_uint "$SEED" && (( SEED >= 1 )) || die "--seed must be an integer >= 1"
PIN=()
if [[ -n "$CPU" ]]; then
  is_uint "$CPU" || die "--cpu must be a CPU number (got '$CPU')"
  command -v taskset >/dev/null 2>&1 || die "--cpu needs taskset (Debian: apt-get install util-linux)"
  taskset -c "$CPU" true 2>/dev/null || die "--cpu: CPU $CPU is not available to this process"
  PIN=(taskset -c "$CPU")
fi
for v in PHI SHEAR_RATE PRESSURE STRESS_RATIO; do
  is_number "${!v}" || die "--$(tr 'A-Z_' 'a-z-' <<<"$v") must be a positive number (got '${!v}')"
done
awk -v x="$PHI" 'BEGIN{exit !(x > 0.3 && x < 0.74)}' || die "--phi must be in (0.3, 0.74)"

command -v "$LMP_BIN" >/dev/null 2>&1 ||
  die "LAMMPS executable '$LMP_BIN' not found (Debian: apt-get install lammps; or --lmp PATH)"
LMP_BIN=$(command -v "$LMP_BIN")
if [[ "$GENERATE_ONLY" == 0 ]]; then
  [[ -x "$FA_BIN" ]] || die "flowarrest executable '$FA_BIN' not found; build it with
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j
or pass --flowarrest PATH"
  FA_BIN="$(cd "$(dirname "$FA_BIN")" && pwd)/$(basename "$FA_BIN")"
fi
mkdir -p "$DATA_DIR"
DATA_DIR=$(cd "$DATA_DIR" && pwd)

export OMP_NUM_THREADS=1

# ---- the model: flowarrest's defaults, written explicitly into both inputs --------------
K_N=1 K_T=1 NU_N=0.5 NU_T=0.25 MU_S=0.3   # pair gran/hooke/history Kn Kt gamma_n gamma_t xmu, dampflag 1
DT_TC=0.02                                # dt = 0.02 t_c, t_c = pi (2 k_n/m - nu_n^2/4)^-1/2, m = 1
SKIN=0.2
CELL_MASS=4.84                            # flowarrest W = c_W N m d^2; LAMMPS W = (N+1) ptemp Pdamp^2
DT=$(awk -v f="$DT_TC" -v kn="$K_N" -v gn="$NU_N" \
  'BEGIN{printf "%.17g", f*atan2(0,-1)/sqrt(2*kn - gn*gn/4)}')
PDAMP=$(awk -v w="$CELL_MASS" 'BEGIN{printf "%.10g", sqrt(w)}')

# Generation (LAMMPS, not timed; the step counts do not depend on N). A 4x larger time
# step and a wide skin while the gas is compressed bring it to its packing quickly; the last
# *_SETTLE steps run at the benchmark time step and skin.
GEN_DT_FACTOR=4 GEN_SKIN=0.5
GEN_SHEAR_COMPRESS=5000 GEN_SHEAR_RELAX=1000 GEN_SHEAR_SETTLE=500
GEN_STRESS_PHI_PRE=0.45 GEN_STRESS_COMPRESS=2000 GEN_STRESS_RELAX=500
GEN_STRESS_BAROSTAT=5000 GEN_STRESS_SETTLE=500

steps_for() {  # steps_for N
  if [[ "$STEPS" == auto ]]; then
    awk -v n="$1" 'BEGIN{s=int(1e8/n+0.5); if (s<1000) s=1000; if (s>20000) s=20000; print s}'
  else
    echo "$STEPS"
  fi
}

# ---- helpers ------------------------------------------------------------------------
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2f", b-a}'; }

fail_with_log() {  # fail_with_log message logfile
  echo "lammps_vs_flowarrest: $1; last lines of $2:" >&2
  tail -n 15 "$2" >&2 || true
  exit 1
}

# one checksum over the given files
md5_of() { md5sum "$@" | awk '{print $1}' | md5sum | awk '{print $1}'; }

# The first or the last thermo row of the first run in a LAMMPS log, as "name=value" words.
lammps_thermo() {  # lammps_thermo logfile which(first|last)
  awk -v which="$2" '
    $1=="Step" {n=split($0,h); inrun=1; next}
    inrun && $1=="Loop" {exit}
    inrun && $1 ~ /^[0-9]+$/ && NF==n {
      row=""; for (i=1;i<=n;i++) row=row h[i] "=" $i " "
      if (which=="first" && first=="") first=row
      last=row
    }
    END {print (which=="first" ? first : last)}' "$1"
}
word() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }

# A column of timeseries.csv at a row: first or last.
series_value() {  # series_value csv column first|last
  awk -F, -v col="$2" -v which="$3" '
    NR==1 {for (i=1;i<=NF;i++) if ($i==col) c=i; next}
    NR==2 {first=$c}
    {last=$c}
    END {print (which=="first" ? first : last)}' "$1"
}
json_top() { sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1"; }

median() { tr ' ' '\n' <<<"$*" | awk 'NF' | sort -g |
  awk '{v[NR]=$1} END{if (NR%2) print v[(NR+1)/2]; else print (v[NR/2]+v[NR/2+1])/2}'; }

# ---- step 1: generate (or reuse) the system -------------------------------------------
generation_key() {  # generation_key case N
  local gen="$HERE/lammps/in.generate_$1"
  local params="case=$1 N=$2 seed=$SEED kn=$K_N kt=$K_T gn=$NU_N gt=$NU_T mu=$MU_S dt=$DT skin=$SKIN"
  local relax=$GEN_SHEAR_RELAX
  [[ "$1" == shear ]] || relax=$GEN_STRESS_RELAX
  params+=" dtf=$GEN_DT_FACTOR gen_skin=$GEN_SKIN relax=$relax"
  if [[ "$1" == shear ]]; then
    params+=" phi=$PHI compress=$GEN_SHEAR_COMPRESS settle=$GEN_SHEAR_SETTLE"
  else
    params+=" p=$PRESSURE ratio=$STRESS_RATIO pdamp=$PDAMP phi_pre=$GEN_STRESS_PHI_PRE"
    params+=" compress=$GEN_STRESS_COMPRESS barostat=$GEN_STRESS_BAROSTAT"
    params+=" settle=$GEN_STRESS_SETTLE"
  fi
  echo "$params input=$(md5_of "$gen")"
}

generate() {  # generate case N dir
  local case=$1 n=$2 dir=$3
  local key; key=$(generation_key "$case" "$n")
  if [[ "$REGENERATE" == 0 && -f "$dir/data.lmp" && -f "$dir/generation.txt" ]] &&
     [[ "$(sed -n 's/^key: //p' "$dir/generation.txt")" == "$key" ]]; then
    echo "  $case N=$n: cached system $(basename "$dir")/data.lmp" \
         "(generated in $(sed -n 's/^seconds: //p' "$dir/generation.txt") s)"
    return
  fi
  mkdir -p "$dir"
  rm -f "$dir/data.lmp" "$dir/generation.txt"
  local vars=(-var N "$n" -var seed "$SEED" -var kn "$K_N" -var kt "$K_T"
              -var gamma_n "$NU_N" -var gamma_t "$NU_T" -var mu "$MU_S" -var dt "$DT"
              -var skin "$SKIN" -var dt_factor "$GEN_DT_FACTOR" -var gen_skin "$GEN_SKIN"
              -var out data.lmp.tmp)
  if [[ "$case" == shear ]]; then
    vars+=(-var phi "$PHI" -var compress_steps "$GEN_SHEAR_COMPRESS"
           -var relax_steps "$GEN_SHEAR_RELAX" -var settle_steps "$GEN_SHEAR_SETTLE")
  else
    vars+=(-var pressure "$PRESSURE" -var ratio "$STRESS_RATIO" -var pdamp "$PDAMP"
           -var phi_pre "$GEN_STRESS_PHI_PRE" -var compress_steps "$GEN_STRESS_COMPRESS"
           -var relax_steps "$GEN_STRESS_RELAX" -var barostat_steps "$GEN_STRESS_BAROSTAT" -var settle_steps "$GEN_STRESS_SETTLE")
  fi
  echo -n "  $case N=$n: generating with LAMMPS ... "
  local t0 t1
  t0=$(now)
  (cd "$dir" && "$LMP_BIN" -in "$HERE/lammps/in.generate_$case" -log generation.log \
     -screen none -nocite "${vars[@]}") ||
    fail_with_log "generation of $case N=$n failed" "$dir/generation.log"
  t1=$(now)
  mv "$dir/data.lmp.tmp" "$dir/data.lmp"
  local summary; summary=$(sed -n 's/^GENERATED //p' "$dir/generation.log" | tail -n 1)
  {
    echo "key: $key"
    echo "seconds: $(elapsed "$t0" "$t1")"
    echo "lammps: $summary"
  } > "$dir/generation.txt"
  echo "$(elapsed "$t0" "$t1") s ($summary)"
}

# ---- step 2: matching inputs ----------------------------------------------------------
write_inputs() {  # write_inputs case N steps dir
  local case=$1 n=$2 steps=$3 dir=$4
  local common
  common=$(cat <<EOF
# Written by bench/lammps_vs_flowarrest.sh: the same system, model and step count as
# flowarrest.json next to it. Run it with: lmp -in in.lammps -log none
units           lj
atom_style      sphere
atom_modify     map array
boundary        p p p
comm_modify     vel yes
read_data       data.lmp

pair_style      gran/hooke/history $K_N $K_T $NU_N $NU_T $MU_S 1
pair_coeff      * *
neighbor        $SKIN bin
neigh_modify    delay 0 every 1 check yes
timestep        $DT

variable        vsph atom mass*PI/6.0
compute         vs all reduce sum v_vsph
variable        phi equal c_vs/vol
compute         cn all contact/atom
compute         ncs all reduce sum c_cn
variable        z equal c_ncs/atoms
thermo_style    custom step ke press pxy v_phi v_z lx xy xz yz
thermo_modify   norm no format float %.10g
thermo          $steps
EOF
)
  if [[ "$case" == shear ]]; then
    cat > "$dir/in.lammps" <<EOF
$common

# fixed-volume simple shear; start on the affine profile, as flowarrest's SLLOD does
variable        vtop equal $SHEAR_RATE*ly
velocity        all ramp vx 0.0 \${vtop} y \$(ylo) \$(yhi) sum yes units box
fix             1 all nve/sphere
fix             2 all deform 1 xy erate $SHEAR_RATE remap v flip yes
run             $steps
EOF
    cat > "$dir/flowarrest.json" <<EOF
{
  "start": {"kind": "data_file", "path": "data.lmp"},
  "contact": {"k_n": $K_N, "k_t": $K_T, "nu_n": $NU_N, "nu_t": $NU_T, "mu_s": $MU_S,
              "contact_velocity": "full"},
  "dt_tc": $DT_TC,
  "skin": $SKIN,
  "protocol": {"kind": "shear_rate", "shear_rate": $SHEAR_RATE},
  "steps": $steps,
  "sample_every": $steps,
  "dump_every": 0,
  "checkpoint_every": 0,
  "checkpoint_every_seconds": 0
}
EOF
  else
    local txy smoothing
    txy=$(awk -v r="$STRESS_RATIO" -v p="$PRESSURE" 'BEGIN{printf "%.10g", -r*p}')
    # the outcome detector wants 4 samples a smoothing window: make the window the run
    smoothing=$(awk -v s="$steps" -v f="$DT_TC" 'BEGIN{printf "%.6g", 4*s*f*1.001}')
    cat > "$dir/in.lammps" <<EOF
$common

# stress control: isotropic pressure (couple xyz), shear stress on xy, free tilts;
# cell mass W = (N+1) ptemp Pdamp^2 = (N+1) $CELL_MASS
fix             1 all nph/sphere x $PRESSURE $PRESSURE $PDAMP y $PRESSURE $PRESSURE $PDAMP &
                z $PRESSURE $PRESSURE $PDAMP couple xyz xy $txy $txy $PDAMP &
                xz 0.0 0.0 $PDAMP yz 0.0 0.0 $PDAMP nreset 1 pchain 0 ptemp 1.0 flip yes
thermo_modify   press 1_press
run             $steps
EOF
    cat > "$dir/flowarrest.json" <<EOF
{
  "start": {"kind": "data_file", "path": "data.lmp"},
  "contact": {"k_n": $K_N, "k_t": $K_T, "nu_n": $NU_N, "nu_t": $NU_T, "mu_s": $MU_S,
              "contact_velocity": "peculiar"},
  "dt_tc": $DT_TC,
  "skin": $SKIN,
  "protocol": {"kind": "stress", "pressure": $PRESSURE, "stress_ratio": $STRESS_RATIO,
               "cell_dof": "volume+shear", "drive_stress": "contact+kinetic",
               "cell_mass": $CELL_MASS},
  "outcome": {"smoothing_tc": $smoothing, "stop_at_arrest": false},
  "steps": $steps,
  "sample_every": $steps,
  "dump_every": 0,
  "checkpoint_every": 0,
  "checkpoint_every_seconds": 0
}
EOF
  fi
}

# ---- step 3: timed runs ---------------------------------------------------------------
# Each sets RUN_LOOP (s), RUN_PROC (s), RUN_BUILDS, RUN_Z (end of run) and RUN_RSS (peak
# resident memory in MB, "-" without GNU time).
GNU_TIME=$(command -v /usr/bin/time || true)
with_peak_rss() {  # with_peak_rss file command...: runs it, writing its peak RSS (kB) to file
  local file=$1; shift
  if [[ -n "$GNU_TIME" ]]; then "${PIN[@]}" "$GNU_TIME" -f '%M' -o "$file" "$@"; else echo - > "$file"; "${PIN[@]}" "$@"; fi
}
rss_mb() { awk 'NR==1 && $1 ~ /^[0-9]+$/ {printf "%.1f", $1/1024; found=1} END{if (!found) printf "-"}' "$1"; }
run_lammps() {  # run_lammps dir rep steps
  local dir=$1 rep=$2 steps=$3 log="runs/lammps-$2.log" t0 t1
  t0=$(now)
  (cd "$dir" && with_peak_rss "runs/lammps-$rep.rss" "$LMP_BIN" -in in.lammps -log "$log" -screen none -nocite) ||
    fail_with_log "LAMMPS run failed in $dir" "$dir/$log"
  t1=$(now)
  RUN_PROC=$(elapsed "$t0" "$t1")
  RUN_RSS=$(rss_mb "$dir/runs/lammps-$rep.rss")
  local loop
  loop=$(grep -m1 '^Loop time of ' "$dir/$log") ||
    fail_with_log "no 'Loop time' in $dir/$log" "$dir/$log"
  # Loop time of X on 1 procs for S steps with N atoms
  RUN_LOOP=$(awk '{print $4}' <<<"$loop")
  [[ "$(awk '{print $9}' <<<"$loop")" == "$steps" ]] ||
    fail_with_log "LAMMPS ran $(awk '{print $9}' <<<"$loop") steps, not $steps" "$dir/$log"
  RUN_BUILDS=$(sed -n 's/^Neighbor list builds = //p' "$dir/$log" | head -n 1)
  local dangerous; dangerous=$(sed -n 's/^Dangerous builds = //p' "$dir/$log" | head -n 1)
  [[ "${dangerous:-0}" == 0 ]] || echo "    warning: LAMMPS reports $dangerous dangerous builds"
  local last; last=$(lammps_thermo "$dir/$log" last)
  RUN_Z=$(printf '%.3f' "$(word "$last" v_z)")
  if [[ "$rep" == 1 ]]; then
    LMP_VERSION=$(head -n 1 "$dir/$log")
    SYS_LMP_Z0=$(word "$(lammps_thermo "$dir/$log" first)" v_z)
  fi
}

run_flowarrest() {  # run_flowarrest dir rep steps
  local dir=$1 rep=$2 steps=$3 out="runs/flowarrest-$2" t0 t1
  t0=$(now)
  (cd "$dir" && with_peak_rss "$out.rss" "$FA_BIN" run flowarrest.json --out "$out" --force --quiet > "$out.out" 2>&1) ||
    fail_with_log "flowarrest run failed in $dir" "$dir/$out.out"
  t1=$(now)
  RUN_PROC=$(elapsed "$t0" "$t1")
  RUN_RSS=$(rss_mb "$dir/$out.rss")
  local summary="$dir/$out/summary.json" series="$dir/$out/timeseries.csv"
  [[ "$(json_top "$summary" status)" == completed ]] ||
    fail_with_log "flowarrest run did not complete in $dir" "$summary"
  [[ "$(json_top "$summary" steps)" == "$steps" ]] ||
    fail_with_log "flowarrest ran $(json_top "$summary" steps) steps, not $steps" "$summary"
  RUN_LOOP=$(json_top "$summary" wall_seconds)
  RUN_ENGINE_BYTES=$(printf '%.0f' "$(json_top "$summary" memory_bytes_per_particle)")
  RUN_BUILDS=$(series_value "$series" neighbor_builds last)
  RUN_Z=$(printf '%.3f' "$(series_value "$series" Z last)")
  if [[ "$rep" == 1 ]]; then
    FA_VERSION=$(json_top "$summary" engine_version)
    SYS_PHI=$(series_value "$series" phi first)
    SYS_Z=$(series_value "$series" Z first)
    local fa_dt; fa_dt=$(json_top "$summary" dt)
    awk -v a="$fa_dt" -v b="$DT" 'BEGIN{d=a-b; if (d<0) d=-d; exit !(d <= 1e-15*b)}' ||
      echo "    warning: flowarrest's dt $fa_dt differs from LAMMPS's $DT"
  fi
}

# ---- main -----------------------------------------------------------------------------
echo "lammps_vs_flowarrest: sizes [$SIZES], cases [$CASES], repeats $REPEATS, steps $STEPS"
echo "  LAMMPS: $LMP_BIN"
[[ "$GENERATE_ONLY" == 1 ]] || echo "  flowarrest: $FA_BIN"
echo "  systems and run outputs: $DATA_DIR"
[[ -z "$CPU" ]] || echo "  timed runs pinned to CPU $CPU"
echo "  model: gran/hooke/history k_n=$K_N k_t=$K_T gamma_n=$NU_N gamma_t=$NU_T mu_s=$MU_S" \
     "dampflag 1; dt=$DT (0.02 t_c); skin $SKIN bin, every step checked"
echo "  load average: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"

ROWS=()
for cs in $CASES; do
  for n in $SIZES; do
    dir="$DATA_DIR/$cs-N$n"
    echo
    echo "== $cs, N = $n"
    generate "$cs" "$n" "$dir"
    [[ "$GENERATE_ONLY" == 0 ]] || continue

    steps=$(steps_for "$n")
    write_inputs "$cs" "$n" "$steps" "$dir"
    rm -rf "$dir/runs"
    mkdir -p "$dir/runs"
    lmp_rates=() fa_rates=()
    for rep in $(seq 1 "$REPEATS"); do
      run_lammps "$dir" "$rep" "$steps"
      l_loop=$RUN_LOOP l_proc=$RUN_PROC l_builds=$RUN_BUILDS l_z=$RUN_Z l_rss=$RUN_RSS
      run_flowarrest "$dir" "$rep" "$steps"
      f_loop=$RUN_LOOP f_proc=$RUN_PROC f_builds=$RUN_BUILDS f_z=$RUN_Z f_rss=$RUN_RSS f_bytes=$RUN_ENGINE_BYTES
      l_rate=$(awk -v n="$n" -v s="$steps" -v t="$l_loop" 'BEGIN{printf "%.6g", n*s/t}')
      f_rate=$(awk -v n="$n" -v s="$steps" -v t="$f_loop" 'BEGIN{printf "%.6g", n*s/t}')
      lmp_rates+=("$l_rate") fa_rates+=("$f_rate")
      printf '  run %d/%d, %d steps: LAMMPS loop %.2f s (process %s s, %s neighbour builds, Z end %s);' \
        "$rep" "$REPEATS" "$steps" "$l_loop" "$l_proc" "$l_builds" "$l_z"
      printf ' flowarrest loop %.2f s (process %s s, %s builds, Z end %s)\n' \
        "$f_loop" "$f_proc" "$f_builds" "$f_z"
    done
    l_med=$(median "${lmp_rates[@]}")
    f_med=$(median "${fa_rates[@]}")
    ratio=$(awk -v f="$f_med" -v l="$l_med" 'BEGIN{printf "%.2f", f/l}')
    ROWS+=("$cs|$n|$steps|$(printf '%.4f' "$SYS_PHI")|$(printf '%.2f' "$SYS_Z")|$(printf '%.2f' "$SYS_LMP_Z0")|$(awk -v x="$l_med" 'BEGIN{printf "%.2f", x/1e6}')|$(awk -v x="$f_med" 'BEGIN{printf "%.2f", x/1e6}')|$ratio|$l_z|$f_z|$l_rss|$f_rss|$f_bytes")
  done
done

[[ "$GENERATE_ONLY" == 0 ]] || { echo; echo "systems ready (--generate-only)"; exit 0; }

HEAD="case|N|steps|phi|Z|Z (LAMMPS)|LAMMPS Mps/s|flowarrest Mps/s|flowarrest/LAMMPS|Z end LAMMPS|Z end flowarrest|LAMMPS peak RSS MB|flowarrest peak RSS MB|flowarrest engine B/particle"
echo
echo "Median over $REPEATS runs each, timestep loop only; Mps/s = 1e6 particle-steps per second."
{ echo "$HEAD"; printf '%s\n' "${ROWS[@]}"; } | column -t -s '|'

cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
echo
echo "Markdown:"
echo
echo "$(date -u +%Y-%m-%d), ${cpu:-unknown CPU}, one core each; ${LMP_VERSION:-LAMMPS}, flowarrest" \
     "${FA_VERSION:-}. Median of $REPEATS alternating runs per code; timestep loop only" \
     "(LAMMPS \"Loop time\", flowarrest summary.json wall_seconds). phi and Z: the generated" \
     "system at step 0, Z from flowarrest (contacts with non-zero normal force, rattlers" \
     "included) and from LAMMPS compute contact/atom; Z end: after the timed run. Peak RSS" \
     "of the last run of each (whole process); engine B/particle: flowarrest's own account of" \
     "its particles, neighbour list, history and contact batch (summary.json)."
echo
echo "| ${HEAD//|/ | } |"
echo "|$(sed 's/[^|]*/---/g' <<<"$HEAD")|"
for row in "${ROWS[@]}"; do echo "| ${row//|/ | } |"; done

# ---- flowarrest's cost per particle-step across the sizes, in one process ----------------
read -r -a size_list <<<"$SIZES"
if (( ${#size_list[@]} > 1 )); then
  if [[ ! -x "$SCALING_BIN" ]]; then
    echo
    echo "(no $SCALING_BIN: the sizes' cost in one process is not measured)"
  else
    pin=(); [[ -z "$CPU" ]] || pin=(taskset -c "$CPU")
    for cs in $CASES; do
      configs=()
      for n in $SIZES; do configs+=("$DATA_DIR/$cs-N$n/flowarrest.json"); done
      echo
      echo "flowarrest, $cs: cost per particle-step across N in one process (blocks of 1e7 particle-steps, 8 rounds):"
      echo
      "${pin[@]}" "$SCALING_BIN" --quiet "${configs[@]}" || die "flowarrest_size_scaling failed for $cs"
      # The smallest packing stacked along z to each larger size that is a multiple of it: the
      # same local structure, so the cost that remains is the size's own.
      base="$DATA_DIR/$cs-N${size_list[0]}/flowarrest.json"
      stacked=("$base")
      for n in "${size_list[@]:1}"; do
        (( n % size_list[0] == 0 )) && stacked+=("$base@1x1x$(( n / size_list[0] ))")
      done
      if (( ${#stacked[@]} > 1 )); then
        echo
        echo "flowarrest, $cs: the N = ${size_list[0]} packing repeated along z (the same local structure), in one process:"
        echo
        "${pin[@]}" "$SCALING_BIN" --quiet "${stacked[@]}" || die "flowarrest_size_scaling failed for $cs (repeated)"
      fi
    done
  fi
fi

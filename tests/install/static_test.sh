#!/usr/bin/env bash
# static.binary: a -DFLOWARREST_STATIC=ON build is one self-contained file. ldd calls it not
# dynamic; under an empty environment (env -i PATH=/usr/bin:/bin) it gives a stress run bit
# for bit the same as the dynamic build's, runs the demo run, and a small campaign to its
# critical values.
# Usage: static_test.sh STATIC_FLOWARREST DYNAMIC_FLOWARREST
set -euo pipefail
static=${1:?usage: static_test.sh STATIC_FLOWARREST DYNAMIC_FLOWARREST}
dynamic=${2:?usage: static_test.sh STATIC_FLOWARREST DYNAMIC_FLOWARREST}
static=$(realpath "$static") dynamic=$(realpath "$dynamic")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "static.binary: $*" >&2; exit 1; }
bare() { env -i PATH=/usr/bin:/bin "$@"; }

linkage=$(ldd "$static" 2>&1 || true)  # ldd exits 1 on a static file
grep -q 'not a dynamic executable' <<<"$linkage" || fail "ldd: $(head -3 <<<"$linkage")"
bare "$static" --version | grep -q '^SIMD levels compiled in: ' || fail "--version under env -i"

cat > "$work/run.json" <<'JSON'
{"N": 300, "seed": 4, "start": {"kind": "random", "phi": 0.1}, "contact": {"mu_s": 0.3},
 "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.5}, "steps": 4000, "sample_every": 200}
JSON
bare "$static" run "$work/run.json" --out "$work/static" --quiet >/dev/null || fail "the run under env -i"
"$dynamic" run "$work/run.json" --out "$work/dynamic" --quiet >/dev/null
cmp -s "$work/static/timeseries.csv" "$work/dynamic/timeseries.csv" || fail "the static build's run differs from the dynamic one's"

# The demo run, the embedded default, from a directory of its own.
(cd "$work" && bare "$static" run --out "$work/demo" --quiet >/dev/null) || fail "the demo run under env -i"
[ -s "$work/demo/summary.json" ] || fail "the demo run wrote no summary"

cat > "$work/campaign.json" <<'JSON'
{"name": "static", "base": {"start": {"kind": "random", "phi": 0.1}, "sample_every": 200},
 "sweep": {"mu_s": [0.3], "stress_ratio": [0.1, 0.8], "pressure": [1e-4], "N": [120], "seeds": 2},
 "duration_tc": 800, "refinement": {"max_points": 0}, "executor": {"workers": 2}}
JSON
bare "$static" campaign launch "$work/campaign.json" --db "$work/c.sqlite" --quiet > "$work/campaign.out" ||
  fail "the campaign under env -i: $(tail -3 "$work/campaign.out")"
bare "$static" query --db "$work/c.sqlite" --sql "SELECT count(*) FROM runs WHERE status = 'done'" --format csv |
  tail -1 | grep -qx 4 || fail "not every run of the campaign is done"
echo "static.binary: not dynamic; under env -i a run bit for bit the dynamic build's, the demo run, a campaign of 4 runs"

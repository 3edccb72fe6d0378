#!/usr/bin/env bash
# Quick start: installs what is missing, builds, and runs flowarrest's main job on its
# embedded default: the quick campaign (configs/quick.json, about 10 minutes on 2 cores),
# which maps flow and arrest at mu_s = 0 and 0.3 and prints the critical-value table, then
# writes its report (tables, figures and a README.md showing them) to out/quick-report/.
# Relaunching reuses every run already in the database.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"

mkdir -p "$ROOT_DIR/out"
DB="$ROOT_DIR/out/quick.sqlite"
echo "==> flowarrest campaign launch configs/quick.json --db $DB"
"$BUILD_DIR/flowarrest" campaign launch "$ROOT_DIR/configs/quick.json" --db "$DB"
echo "==> flowarrest report all --db $DB --out out/quick-report"
"$BUILD_DIR/flowarrest" report all --db "$DB" --out "$ROOT_DIR/out/quick-report"

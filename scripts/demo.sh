#!/usr/bin/env bash
# Quick start: installs what is missing, builds, and runs flowarrest's main job on its
# embedded default (configs/demo.json), printing the result.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"

OUT_DIR="$ROOT_DIR/out/demo"
mkdir -p "$ROOT_DIR/out"
echo "==> flowarrest run (embedded configs/demo.json) -> $OUT_DIR"
"$BUILD_DIR/campaign/flowarrest" run --out "$OUT_DIR" --force

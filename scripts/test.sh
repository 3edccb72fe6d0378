#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with ctest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
install_slurm_packages

echo "==> ctest"
cd "$BUILD_DIR"
ctest --output-on-failure -j"$(nproc)" --timeout 600

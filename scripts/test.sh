#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with ctest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
install_slurm_packages
install_browser

echo "==> ctest"
cd "$BUILD_DIR"
ctest --output-on-failure -j"$(nproc)" --timeout 600 --label-exclude package
# The packages last, one at a time: the .deb (installed with dpkg and removed again) and the
# static build with its .tar.gz, which compiles the program again for some minutes.
echo "==> ctest --label-regex package"
ctest --output-on-failure --label-regex package

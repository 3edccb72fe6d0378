#!/usr/bin/env bash
# Shared set-up for demo.sh and test.sh: installs the Debian packages the build needs (only
# those missing), then configures and builds the Release tree in build/. On a system without
# dpkg and apt it checks for what the build needs instead, and stops naming what is missing.
# Sourced, not run: it leaves BUILD_DIR set for the caller.
set -euo pipefail

ROOT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${FLOWARREST_BUILD_DIR:-$ROOT_DIR/build}"

PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev nlohmann-json3-dev libfmt-dev libspdlog-dev libcli11-dev
  libsqlite3-dev libsqlitecpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-math-dev libgsl-dev libcmark-gfm-dev libcmark-gfm-extensions-dev
  gnuplot-nox help2man dpkg-dev
)

# For the Slurm executor's tests: a private single-node cluster (scripts/slurm-cluster.sh).
# Optional: when they cannot be installed, those tests are skipped with a message.
SLURM_PACKAGES=(slurmctld slurmd slurm-client munge)

missing_of() {  # missing_of PACKAGE...: those not installed
  local pkg
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || echo "$pkg"
  done
}

apt_install() {  # apt_install PACKAGE...: installs those missing; fails when apt-get fails
  local missing sudo=""
  have_apt || return 1
  missing=$(missing_of "$@")
  [ -z "$missing" ] && return 0
  echo "==> installing missing packages:" $missing
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  # shellcheck disable=SC2086
  $sudo apt-get update -qq &&
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      -o DPkg::Lock::Timeout=300 $missing
}

have_apt() { command -v dpkg-query >/dev/null && command -v apt-get >/dev/null; }

# Debian: install what is missing. Elsewhere (no dpkg/apt, e.g. a cluster with modules):
# check for what the build needs, name what is missing with its package names, and stop.
install_missing_packages() {
  if have_apt; then
    apt_install "${PACKAGES[@]}"
  else
    echo "==> no dpkg/apt here: checking for what the build needs (scripts/check-build-deps.sh)"
    "$ROOT_DIR/scripts/check-build-deps.sh" || exit 1
  fi
}

# For report.browser: headless Chromium renders a report's index.html. Optional like Slurm.
install_browser() {
  apt_install chromium ||
    echo "==> warning: Chromium could not be installed; the report.browser test will be skipped" >&2
}

install_slurm_packages() {
  apt_install "${SLURM_PACKAGES[@]}" ||
    echo "==> warning: Slurm could not be installed; the slurm.* tests will be skipped" >&2
}

build_release() {
  echo "==> configuring and building (Release) in $BUILD_DIR"
  cmake -S "$ROOT_DIR" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j"$(nproc)"
}

install_missing_packages
build_release

#!/usr/bin/env bash
# setup.without_apt: scripts/setup.sh on a system without dpkg and apt (a PATH without them)
# does not try apt. With cmake missing too it names cmake with its apt, dnf, Spack and conda
# packages and exits non-zero before building; with everything there, the check passes.
# Usage: setup_without_apt_test.sh SOURCE_DIR
set -uo pipefail
src=${1:?usage: setup_without_apt_test.sh SOURCE_DIR}
fail() { echo "setup.without_apt: $*" >&2; exit 1; }
bin=$(mktemp -d)
trap 'rm -rf "$bin"' EXIT
path_without() {  # path_without DIR NAME...: DIR with every tool on PATH but dpkg*, apt* and NAME...
  local dir=$1
  shift
  mkdir -p "$dir"
  ln -s /usr/local/bin/* /usr/bin/* /bin/* "$dir"/ 2>/dev/null  # a name twice (merged /bin): the first
  rm -f "$dir"/dpkg* "$dir"/apt*
  local name
  for name in "$@"; do rm -f "$dir/$name"; done
}

path_without "$bin/no-cmake" cmake
out=$(cd "$src" && PATH="$bin/no-cmake" FLOWARREST_BUILD_DIR="$bin/build" bash -c 'source scripts/setup.sh' 2>&1)
status=$?
[ "$status" -ne 0 ] || fail "exit status 0 without cmake"
grep -q 'no dpkg/apt here' <<<"$out" || fail "it did not say there is no dpkg/apt: $out"
grep -q 'installing missing packages' <<<"$out" && fail "it tried apt: $out"
grep -qE '^  cmake +cmake +cmake +cmake +cmake$' <<<"$out" || fail "cmake and its packages not named: $out"
grep -qE 'apt +dnf +Spack +conda' <<<"$out" || fail "no apt, dnf, Spack and conda columns: $out"
[ ! -e "$bin/build" ] || fail "it configured a build anyway"

path_without "$bin/all"
out=$(PATH="$bin/all" "$src/scripts/check-build-deps.sh" 2>&1) || fail "with everything there the check fails: $out"
grep -q 'everything the build needs is there' <<<"$out" || fail "$out"
echo "setup.without_apt: names cmake and its packages, tries no apt; passes with everything there"

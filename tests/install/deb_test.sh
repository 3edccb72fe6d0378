#!/usr/bin/env bash
# package.deb: cpack's .deb of this build. Its Depends name the package of every shared library
# the binary needs, or one it provides (read off the binary with readelf and dpkg -S);
# installed with dpkg it runs
# `flowarrest --version` and the demo run from the installed configs; it is removed again.
# Needs root and dpkg: skipped (77) without them, or when a flowarrest package is installed
# already (the test would replace it).
# Usage: deb_test.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: deb_test.sh BUILD_DIR}
fail() { echo "package.deb: $*" >&2; exit 1; }
if [ "$(id -u)" -ne 0 ] || ! command -v dpkg >/dev/null || ! command -v dpkg-shlibdeps >/dev/null; then
  echo "package.deb: skipped: needs root, dpkg and dpkg-shlibdeps (dpkg-dev)"; exit 77
fi
if dpkg-query -W -f='${Status}' flowarrest 2>/dev/null | grep -q "install ok installed"; then
  echo "package.deb: skipped: a flowarrest package is installed already"; exit 77
fi
work=$(mktemp -d)
trap 'dpkg -r flowarrest >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

cpack -G DEB -B "$work" --config "$build/CPackConfig.cmake" >"$work/cpack.log" 2>&1 || fail "cpack: $(tail -3 "$work/cpack.log")"
deb=$(ls "$work"/flowarrest_*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
# The package names Depends lists, versions and alternatives' bars aside.
read -r -a depended <<<"$(sed 's/([^)]*)//g; s/[,|]/ /g' <<<"$depends")"
dpkg-deb -x "$deb" "$work/root"
for soname in $(readelf -d "$work/root/usr/bin/flowarrest" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
  library=$(ldconfig -p | awk -v so="$soname" '$1 == so { print $NF; exit }')
  [ -n "$library" ] || fail "$soname: not found by ldconfig"
  owner=$(dpkg -S "$(readlink -f "$library")" 2>/dev/null | head -1 | cut -d: -f1) ||
    owner=$(dpkg -S "$library" | head -1 | cut -d: -f1)
  # The owner, or a virtual package it provides (libspdlog1.10 provides libspdlog1.10-fmt9).
  names="$owner $(dpkg-query -W -f='${Provides}' "$owner" | sed 's/([^)]*)//g; s/,/ /g')"
  found=""
  for name in $names; do
    for dep in "${depended[@]}"; do [ "$dep" = "${name%%:*}" ] && found=$name; done
  done
  [ -n "$found" ] || fail "$soname is $owner's, which Depends lacks: $depends"
done

dpkg -i "$deb" >"$work/dpkg.log" 2>&1 || fail "dpkg -i: $(tail -3 "$work/dpkg.log")"
/usr/bin/flowarrest --version | head -1 | grep -q '^flowarrest ' || fail "the installed --version"
[ -s /usr/share/man/man1/flowarrest.1 ] || fail "no installed man page"
(cd "$work" && /usr/bin/flowarrest run /usr/share/flowarrest/configs/demo.json --out "$work/demo" --quiet >/dev/null) ||
  fail "the demo run from the installed configs"
[ -s "$work/demo/summary.json" ] || fail "the demo run wrote no summary"
echo "package.deb: Depends covers every library the binary needs ($depends); installed, it ran the demo"

#!/usr/bin/env bash
# package.static: the static build (-DFLOWARREST_STATIC=ON, in BUILD_DIR/static) and its
# .tar.gz from cpack: the archive holds the binary, the configs, the docs and the man page,
# and the binary from the archive passes static_test.sh (not dynamic; under env -i a run bit
# for bit the dynamic build's, and a small campaign). Minutes of compiling: label `package`.
# Usage: static_build_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=${1:?usage: static_build_test.sh SOURCE_DIR BUILD_DIR}
build=${2:?usage: static_build_test.sh SOURCE_DIR BUILD_DIR}
fail() { echo "package.static: $*" >&2; exit 1; }
static="$build/static"
cmake -S "$src" -B "$static" -DFLOWARREST_STATIC=ON -DFLOWARREST_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$static" --target flowarrest flowarrest_man -j"$(nproc)" >"$static/build.log" 2>&1 ||
  fail "the static build: $(grep -m3 -i error "$static/build.log")"
(cd "$static" && cpack -G TGZ >cpack.log 2>&1) || fail "cpack: $(tail -3 "$static/cpack.log")"
archive=$(ls "$static"/flowarrest-*-linux-x86_64-static.tar.gz)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tar -xzf "$archive" -C "$work"
top="$work/$(basename "$archive" .tar.gz)"
for f in bin/flowarrest share/man/man1/flowarrest.1 share/doc/flowarrest/README.md share/doc/flowarrest/db/README.md \
         share/flowarrest/configs/quick.json share/flowarrest/configs/demo.json; do
  [ -s "$top/$f" ] || fail "$(basename "$archive") has no $f"
done
"$src/tests/install/static_test.sh" "$top/bin/flowarrest" "$build/flowarrest"
echo "package.static: $(basename "$archive") ($(du -h "$archive" | cut -f1)) holds the binary, configs, docs and man page"

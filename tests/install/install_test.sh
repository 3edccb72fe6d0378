#!/usr/bin/env bash
# install.prefix: `cmake --install` into a temporary prefix, then the installed copy alone: its
# version, its man page, every installed config read from where it was installed (campaigns
# checked with --check, runs resolved with --print-config), and a short run from there.
# Usage: install_test.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: install_test.sh BUILD_DIR}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
fail() { echo "install.prefix: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >/dev/null
fa="$prefix/bin/flowarrest"
[ -x "$fa" ] || fail "no bin/flowarrest"
"$fa" --version | head -1 | grep -q '^flowarrest [0-9]' || fail "--version: $("$fa" --version)"
for doc in share/doc/flowarrest/README.md share/doc/flowarrest/db/README.md; do
  [ -s "$prefix/$doc" ] || fail "no $doc"
done
if command -v help2man >/dev/null; then
  page="$prefix/share/man/man1/flowarrest.1"
  [ -s "$page" ] || fail "no man page"
  grep -q '^\.TH FLOWARREST' "$page" || fail "the man page has no .TH line"
  grep -q 'flowarrest campaign launch' "$page" || fail "the man page lacks the subcommands' help"
  if grep -qF "$(cd "$build" && pwd)" "$page"; then fail "the man page names the build directory"; fi
fi

configs="$prefix/share/flowarrest/configs"
checked=0
while IFS= read -r config; do
  case "$config" in */paper_values.json) continue ;; esac  # published values, not a config
  if grep -q '"sweep"' "$config"; then
    "$fa" campaign launch "$config" --db "$prefix/check.sqlite" --check >/dev/null 2>"$prefix/err" ||
      fail "$config: $(cat "$prefix/err")"
  else
    "$fa" run "$config" --print-config >/dev/null 2>"$prefix/err" || fail "$config: $(cat "$prefix/err")"
  fi
  checked=$((checked + 1))
done < <(find "$configs" -name '*.json' | sort)
[ "$checked" -ge 20 ] || fail "only $checked configs installed"
# A run from the installed configs, from another directory: nothing of the checkout is needed.
(cd "$prefix" && "$fa" run share/flowarrest/configs/nve_gas.json --out "$prefix/gas" --quiet) ||
  fail "the installed nve_gas.json does not run"
[ -s "$prefix/gas/summary.json" ] || fail "the run wrote no summary"
echo "install.prefix: $checked installed configs read, a run from the installed copy done"

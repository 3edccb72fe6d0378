#!/usr/bin/env bash
# report.browser: the page `report all` writes, index.html, opened in a real browser. Headless
# Chromium renders a report (of the committed precision benchmark's database) to a PNG and
# dumps the rendered DOM: every figure of the README is there as an inline SVG, every table
# of the README is a table with all its rows, and the page has no script and fetches nothing.
# Skipped (77) without chromium.
# Usage: browser_test.sh FLOWARREST SOURCE_DIR
set -euo pipefail
fa=${1:?usage: browser_test.sh FLOWARREST SOURCE_DIR}
src=${2:?usage: browser_test.sh FLOWARREST SOURCE_DIR}
fail() { echo "report.browser: $*" >&2; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "report.browser: skipped: no chromium (Debian chromium)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$fa" campaign restore "$src/bench/precision/likelihood.sql" --db "$work/p.sqlite" >/dev/null
"$fa" report all --db "$work/p.sqlite" --out "$work/report" >/dev/null 2>&1
page="$work/report/index.html"
[ -s "$page" ] || fail "no index.html"
if grep -qiE '<script|src="(https?:)?//' "$page"; then fail "the page has a script or fetches something"; fi

run_browser() { timeout 120 "$browser" --headless --no-sandbox --disable-gpu --user-data-dir="$work/profile" "$@" 2>/dev/null; }
run_browser --dump-dom "file://$page" > "$work/dom.html" || fail "chromium could not render the page"
run_browser --screenshot="$work/page.png" --window-size=1300,6000 "file://$page" >/dev/null ||
  fail "chromium made no screenshot"
[ "$(stat -c %s "$work/page.png")" -gt 50000 ] || fail "the screenshot is nearly empty"

readme="$work/report/README.md"
figures=$(grep -c '^!\[' "$readme")
[ "$figures" -ge 3 ] || fail "the README has only $figures figures"
drawn=$(grep -o '<svg' "$work/dom.html" | wc -l)
[ "$drawn" -eq "$figures" ] || fail "$drawn inline SVGs in the rendered page for the README's $figures figures"
tables=$(grep -cE '^\|[-:| ]+\|$' "$readme")
rendered=$(grep -o '<table' "$work/dom.html" | wc -l)
[ "$rendered" -eq "$tables" ] || fail "$rendered tables rendered for the README's $tables"
rows=$(grep -cE '^\|' "$readme")        # every table line, header and separator included
tr=$(grep -o '<tr' "$work/dom.html" | wc -l)
[ "$tr" -eq $((rows - tables)) ] || fail "$tr table rows rendered for the README's $((rows - tables))"
echo "report.browser: Chromium drew $drawn figures inline and $rendered tables with their $tr rows"

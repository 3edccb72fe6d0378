#!/usr/bin/env bash
# docs.no_outside_citations: the repository explains itself. Usage: docs_citations_test.sh SOURCE_DIR
#
# Fails when a file tracked by git
#   1. cites a document that is not in the repository (the project's design notes, method or
#      statistics notes, or anything under a sibling "shared" folder): code comments, READMEs,
#      scripts and tests cite docs/ and the literature instead; or
#   2. cites a docs/NAME.md that does not exist, or a page of docs/ links to a sibling NAME.md
#      that does not exist.
# Skips (exit 77) when SOURCE_DIR is not a git checkout, since then "tracked" has no meaning.
set -uo pipefail

src=${1:?usage: docs_citations_test.sh SOURCE_DIR}
self=tests/docs_citations_test.sh

if ! command -v git >/dev/null 2>&1; then
  echo "SKIP: git is not installed, so the tracked files cannot be listed"
  exit 77
fi
if ! git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "SKIP: $src is not a git checkout (git says: $(git -C "$src" rev-parse 2>&1 | head -n 1))"
  exit 77
fi

status=0

# 1. Documents outside the repository. The pattern is assembled so that this file does not match
# itself; it is left out of the search all the same.
outside='DESIGN''\.md|method[- ]notes|statistics[- ]notes|style-examples\.md|slurm-multinode\.md|\.\./shared/'
hits=$(git -C "$src" grep -n -I -E "$outside" -- . ":(exclude)$self")
rc=$?
if [ "$rc" -eq 0 ]; then
  echo "FAIL: these lines cite documents that are not in the repository; cite a page of docs/"
  echo "(or the literature) instead:"
  echo "$hits"
  status=1
elif [ "$rc" -ne 1 ]; then
  echo "FAIL: git grep failed (exit $rc)"
  status=1
fi

# 2a. Every docs/NAME.md cited anywhere exists.
cited=$(git -C "$src" grep -h -o -I -E 'docs/[A-Za-z0-9_-]+\.md' -- . ":(exclude)$self" | sort -u)
for path in $cited; do
  if [ ! -f "$src/$path" ]; then
    echo "FAIL: $path is cited but does not exist:"
    git -C "$src" grep -n -I -F "$path" -- . ":(exclude)$self"
    status=1
  fi
done

# 2b. Every link from a page of docs/ to a sibling page, [text](NAME.md) or (NAME.md#anchor), exists.
for page in $(git -C "$src" ls-files -- 'docs/*.md'); do
  for target in $(grep -o -E '\]\([A-Za-z0-9_-]+\.md(#[^)]*)?\)' "$src/$page" | sed -E 's/^\]\(([^)#]+).*$/\1/' | sort -u); do
    if [ ! -f "$src/docs/$target" ]; then
      echo "FAIL: $page links to $target, which does not exist in docs/"
      status=1
    fi
  done
done

if [ "$status" -eq 0 ]; then
  echo "ok: no citation of a document outside the repository; every cited docs/ page exists ($(echo "$cited" | wc -w) cited)"
fi
exit "$status"

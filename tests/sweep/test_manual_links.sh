#!/usr/bin/env bash
# The manual as a newcomer reads it: README.md at most 300 lines (the command pages live under
# docs/), and every relative link of README.md, docs/, python/README.md and data/paper/README.md
# names a file or folder that is there.
set -uo pipefail
root=$1
source "$(dirname "$0")/../cli/common.sh"
lines=$(wc -l <"$root/README.md")
[ "$lines" -le 300 ] || fail "README.md has $lines lines, more than 300: move the detail to a page under docs/"
for page in "$root/README.md" "$root"/docs/*.md "$root/python/README.md" "$root/data/paper/README.md"; do
  folder=$(dirname "$page")
  while IFS= read -r target; do
    case "$target" in http*|\#*|mailto:*) continue ;; esac
    [ -e "$folder/${target%%#*}" ] || fail "${page#"$root"/}: the link ($target) names nothing"
  done < <(grep -o '](\([^)[:space:]]*\))' "$page" | sed 's/^](\(.*\))$/\1/')
done
finish "manual links"

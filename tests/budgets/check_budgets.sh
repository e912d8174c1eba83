#!/usr/bin/env bash
# The code's budgets (DEVELOPERS.md, "How we write code"): no source file outside tests/ over
# 500 lines, and no public header (*/include/granmod/**) that includes a private one (anything
# but <...> and "granmod/..."). Whether each public header compiles alone is the build's
# check (tests/budgets/CMakeLists.txt).
set -uo pipefail
root=$1
source "$(dirname "$0")/../cli/common.sh"
cd "$root" || exit 1
checked=0
while IFS= read -r file; do
  checked=$((checked + 1))
  lines=$(wc -l <"$file")
  [ "$lines" -le 500 ] || fail "$file has $lines lines, more than 500: split it by what its parts are for"
done < <(git ls-files -- '*.cpp' '*.hpp' '*.py' '*.sh' | grep -v '^tests/')
while IFS= read -r header; do
  private=$(grep -n '^#include "' "$header" | grep -v '#include "granmod/')
  [ -z "$private" ] || fail "$header includes a private header: $private"
done < <(git ls-files -- '*/include/granmod/*.hpp')
echo "$checked source files within 500 lines"
finish budgets

#!/usr/bin/env bash
# The code's budgets (DEVELOPERS.md, "How we write code"): no source file outside tests/ over
# 500 lines, no function over 80, and no public header (*/include/granmod/**) that includes a
# private one (anything but <...> and "granmod/..."). Whether each public header compiles alone
# is the build's check (tests/budgets/CMakeLists.txt).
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
# Functions (members included) at most 80 lines, by universal-ctags' extents.
if ! ctags --version 2>/dev/null | grep -q "Universal Ctags"; then
  fail "universal-ctags is missing (the quick start installs it)"
else
  while read -r length name file line; do
    fail "$file:$line: $name is $length lines, more than 80"
  done < <(git ls-files -- '*.cpp' '*.hpp' | grep -v '^tests/' |
           xargs ctags -x --c++-kinds=f --fields=+ne --_xformat='%{line} %{end} %N %F' 2>/dev/null |
           awk '$2 - $1 + 1 > 80 {print $2 - $1 + 1, $3, $4, $1}')
fi
echo "$checked source files within 500 lines"
finish budgets

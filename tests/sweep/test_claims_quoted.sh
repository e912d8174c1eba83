#!/usr/bin/env bash
# data/paper/README.md's claims table is the one the notebook wrote from data/paper (claims.md), verbatim:
# no number in it is typed by hand.
set -uo pipefail
root=$1
source "$(dirname "$0")/../cli/common.sh"
claims=$root/data/paper/claims.md
quoted=$root/data/paper/README.md
[ -s "$claims" ] || fail "$claims missing: run the notebook on data/paper (data/README.md)"
rows=0
while IFS= read -r line; do
  rows=$((rows + 1))
  grep -qxF -- "$line" "$quoted" || fail "data/paper/README.md does not quote claims.md's row: $line"
done < <(grep '^| (.) ' "$claims")
[ "$rows" -eq 5 ] || fail "claims.md has $rows claim rows, not 5"
finish "claims quoted"

#!/usr/bin/env bash
# The notebooks run headless on the small sweep's tables and write non-empty figures.
set -uo pipefail
notebooks=$1
sweep=$2
figures=$3
source "$(dirname "$0")/../cli/common.sh"
rm -rf "$figures"
export GRANMOD_SWEEP=$sweep GRANMOD_FIGURES=$figures PYDEVD_DISABLE_FILE_VALIDATION=1
jupyter nbconvert --to notebook --execute "$notebooks/figures.ipynb" --output-dir "$work" \
  >"$work/nbconvert.log" 2>&1 || fail "figures.ipynb failed: $(tail -5 "$work/nbconvert.log")"
for png in zeta_vs_Z chi_vs_Z bulk_vs_Z shear_vs_Z ladder zeta_vs_mechanisms; do
  [ -s "$figures/$png.png" ] || fail "$png.png missing or empty"
  head -c 8 "$figures/$png.png" | od -An -c | grep -q "P   N   G" || fail "$png.png is not a PNG"
done
# The claims table data/paper/README.md quotes: five claims, one row each, every one with numbers.
[ "$(grep -c '^| (.) ' "$figures/claims.md")" -eq 5 ] || fail "claims.md: $(cat "$figures/claims.md")"
grep '^| (.) ' "$figures/claims.md" | grep -qv '[0-9]' && fail "a claims row has no number"
finish "notebooks"

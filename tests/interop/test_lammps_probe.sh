#!/usr/bin/env bash
# Probes at scale in LAMMPS: export-lammps --probe writes the deck, Debian's lmp runs it on 2 MPI
# ranks, import-probe reads the states back. Its moduli must equal granmod's own probe of the
# same state R (LAMMPS's relaxed one, springs included): the bulk modulus to 1e-3, the shear
# modulus to 1e-2 (LAMMPS applies the simple shear, granmod the symmetric one; they differ by
# a rotation whose effect is of order p / G, 0.8 % here). Skipped (status 77) without lmp.
set -u
granmod=$1
data=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/data
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"
lmp=$(command -v lmp || command -v lmp_serial || true)
if [ -z "$lmp" ] || ! command -v mpirun >/dev/null; then
  echo "test_lammps_probe: lmp or mpirun not found (Debian: lammps openmpi-bin); skipped"
  exit 77
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
"$granmod" import "$data/lammps_packing.data" --friction 0.3 --relax --out "$work/packing.json" >/dev/null \
  || fail "import: status $?"
for mode in volume shear; do
  "$granmod" export-lammps "$work/packing.json" --out "$work/$mode" --probe "$mode" >/dev/null \
    || fail "export-lammps --probe $mode: status $?"
  (cd "$work/$mode" && mpirun -np 2 "$lmp" -in in.probe -log none >lammps.out 2>&1) \
    || fail "lmp on the $mode deck: $(tail -3 "$work/$mode/lammps.out")"
  "$granmod" import-probe "$work/$mode" --compare --format json >"$work/$mode.json" \
    || fail "import-probe $mode: status $?"
  /usr/bin/python3 - "$work/$mode.json" "$mode" <<'PY' || fail "$mode: LAMMPS's modulus against granmod's"
import json, sys
out, mode = json.load(open(sys.argv[1])), sys.argv[2]
tolerance = 1e-3 if mode == "volume" else 1e-2
difference = out["granmod_probe"]["relative_difference"]
print(f"{mode}: LAMMPS {out['modulus']:.6g} Pa, granmod {out['granmod_probe']['modulus']:.6g} Pa, "
      f"LAMMPS / granmod - 1 = {difference:.3g}; chi {out['chi']['mean_ratio']:.3g} against "
      f"{out['granmod_probe']['chi']:.3g}; LAMMPS steps {out['steps']}")
assert abs(difference) < tolerance, difference
assert all(r < 2e-4 for r in out["unbalanced_force_ratio"].values()), out["unbalanced_force_ratio"]
assert out["contacts"]["reference"] > 800 and out["contacts"]["lost"] < 5
PY
done
finish lammps_probe

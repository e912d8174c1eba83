#!/usr/bin/env bash
# Probes at scale in LAMMPS: export-lammps --probe writes the deck, Debian's lmp runs it on 2 MPI
# ranks, import-probe reads the states back. Its moduli must equal granmod's own probe of the
# same state R (LAMMPS's relaxed one, springs included, with the increment LAMMPS applied).
# At the paper's strain (a stress change of ~1 % of p) the two relaxations (LAMMPS's damped
# dynamics, granmod's FIRE) end in nearby equilibria, the nearer the smaller the strain: the
# bulk modulus to 1e-3 at the decks' default balance 1e-4, to 1e-4 at 1e-5; the shear modulus
# to 1e-2 (on the packing of unequal spheres one contact opens on LAMMPS's path and not on
# granmod's: 4e-3). At a hundredth of that strain, balanced to 1e-9, the paths agree: the shear
# modulus of the unequal spheres (uniform, d within 15 % of the mean, mu_prep 0.3) to 1e-4
# (bench/README.md, "Probes in LAMMPS": 1.5-2.9e-5 on four such packings) (issue 43).
# Skipped (status 77) without lmp.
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
"$granmod" pack --n 400 --p0 1e5 --mu-prep 0.3 --sizes uniform --size-width 0.15 --seed 2 \
  --out "$work/unequal.json" >/dev/null || fail "pack of unequal spheres: status $?"
# packing:mode:balance:strain (a fraction of the default strain):tolerance on LAMMPS / granmod - 1
for run in packing:volume:1e-4:1:1e-3 packing:shear:1e-4:1:1e-2 unequal:volume:1e-5:1:1e-4 \
  unequal:shear:1e-5:1:1e-2 unequal:shear:1e-9:0.01:1e-4; do
  IFS=: read -r packing mode balance fraction tolerance <<<"$run"
  deck="$work/${packing}_${mode}_$balance"
  strain=()
  if [ "$fraction" != 1 ]; then
    strain=(--strain "$(/usr/bin/python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['strain'] * $fraction)" \
      "$work/${packing}_${mode}_1e-5/probe.json")") || fail "the default strain of $packing $mode"
  fi
  "$granmod" export-lammps "$work/$packing.json" --out "$deck" --probe "$mode" --tolerance "$balance" "${strain[@]}" \
    >/dev/null || fail "export-lammps $packing --probe $mode: status $?"
  (cd "$deck" && mpirun -np 2 "$lmp" -in in.probe -log none >lammps.out 2>&1) \
    || fail "lmp on the $packing $mode deck: $(tail -3 "$deck/lammps.out")"
  "$granmod" import-probe "$deck" --compare --format json >"$deck.json" \
    || fail "import-probe $packing $mode: status $?"
  /usr/bin/python3 - "$deck.json" "$mode" "$balance" "$tolerance" <<'PY' || fail "$run: LAMMPS's modulus against granmod's"
import json, sys
out, mode, balance, tolerance = json.load(open(sys.argv[1])), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
difference = out["granmod_probe"]["relative_difference"]
print(f"{mode}: LAMMPS {out['modulus']:.6g} Pa, granmod {out['granmod_probe']['modulus']:.6g} Pa, "
      f"LAMMPS / granmod - 1 = {difference:.3g}; chi {out['chi']['mean_ratio']:.3g} against "
      f"{out['granmod_probe']['chi']:.3g}; LAMMPS steps {out['steps']}")
assert abs(difference) < tolerance, difference
# granmod measures the imbalance from the dumped contacts, which rebuild LAMMPS's own forces to
# ~5e-9 of the mean contact force at the deck's mu_f 10 (bench/README.md, "Probes in LAMMPS").
floor = max(2 * balance, 1e-8)
assert all(r < floor for r in out["unbalanced_force_ratio"].values()), out["unbalanced_force_ratio"]
assert out["contacts"]["reference"] > 800 and out["contacts"]["lost"] < 5
PY
done
finish lammps_probe

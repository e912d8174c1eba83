#!/usr/bin/env bash
# granmod-mpi (PETSc, MPI) against the serial exact rung, `granmod probe --linear --solver
# cholmod-minres`, on 1 and 2 ranks: MUMPS's Cholesky, GAMG and GAMG smoothed by additive
# Schwarz (gamg-asm) as MINRES's preconditioner, on a
# near-isostatic frictional packing (Z* 4.7) and a frictionless-made one (Z* 6.2), both laws:
# the whole tensor to 1e-8 of the serial one, the same degrees of freedom; bad input refused
# with status 2 and one line naming it. Skipped (77) without mpirun.
set -u
granmod=$1
granmod_mpi=$2
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"
command -v mpirun >/dev/null || { echo "mpirun not found (Debian: openmpi-bin); skipped"; exit 77; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
"$granmod" pack --n 200 --p0 1e5 --mu-prep 0.3 --seed 1 --out "$work/frictional.json" --quiet || fail "pack mu 0.3"
"$granmod" pack --n 200 --p0 1e5 --mu-prep 0 --seed 1 --out "$work/frictionless.json" --quiet || fail "pack mu 0"
for run in frictional:no-slip frictionless:no-slip frictionless:frictionless; do
  IFS=: read -r packing law <<<"$run"
  "$granmod" probe "$work/$packing.json" --linear --law "$law" --solver cholmod-minres --format json \
    >"$work/serial.json" || fail "serial $run"
  for preconditioner in mumps gamg gamg-asm; do
    for ranks in 1 2; do
      mpirun -np "$ranks" "$granmod_mpi" "$work/$packing.json" --law "$law" --preconditioner "$preconditioner" \
        --format json >"$work/mpi.json" 2>"$work/mpi.err" || fail "$run $preconditioner $ranks: $(tail -2 "$work/mpi.err")"
      /usr/bin/python3 - "$work/serial.json" "$work/mpi.json" "$ranks" "$preconditioner" <<'PY' || fail "$run $preconditioner on $ranks rank(s)"
import json, sys
serial, mpi, ranks = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), int(sys.argv[3])
# gamg-asm: at least four Schwarz blocks a rank
assert (mpi["subdomains"] >= 4 * ranks) if sys.argv[4] == "gamg-asm" else mpi["subdomains"] == 0, mpi["subdomains"]
# The Schwarz smoother solves what the coarse space misses: tens of iterations, where GAMG alone
# needs about 300 on the frictional packing (docs/mpi.md).
assert sys.argv[4] != "gamg-asm" or max(mpi["iterations"]) <= 100, mpi["iterations"]
scale = max(abs(v) for row in serial["stiffness_voigt"] for v in row)
worst = max(abs(a - b) for ra, rb in zip(serial["stiffness_voigt"], mpi["stiffness_voigt"]) for a, b in zip(ra, rb))
print(f"{mpi['solver']}: iterations {mpi['iterations']}, tensor within {worst / scale:.1e}")
assert worst <= 1e-8 * scale, worst / scale
for key in ("bulk", "shear_iso", "shear_12"):
    assert abs(mpi[key] / serial[key] - 1) <= 1e-8, key
assert mpi["degrees_of_freedom"] == serial["degrees_of_freedom"] and mpi["ranks"] == ranks
assert mpi["residual"] <= 1e-9 and len(mpi["iterations"]) == 6
assert mpi["peak_memory_bytes_per_rank"] > 0 and set(mpi["stage_seconds"]) == {"assemble", "setup", "solve"}
PY
    done
  done
done
# Bad input: status 2, nothing on stdout, one line naming what is wrong.
expect_mpi_error() {
  local word=$1; shift
  local out status
  out=$(mpirun -np 2 "$granmod_mpi" "$@" 2>"$work/err"); status=$?
  [ "$status" -eq 2 ] || fail "$*: status $status, expected 2 ($(cat "$work/err"))"
  [ -z "$out" ] || fail "$*: stdout not empty"
  grep -q -- "$word" "$work/err" || fail "$*: stderr does not name '$word': $(cat "$work/err")"
}
expect_mpi_error "$work/missing.json" "$work/missing.json"
expect_mpi_error "--preconditioner" "$work/frictional.json" --preconditioner ilu
expect_mpi_error "--subdomain-spheres" "$work/frictional.json" --preconditioner gamg-asm --subdomain-spheres 0
expect_mpi_error "--overlap" "$work/frictional.json" --preconditioner gamg-asm --overlap -1
finish petsc_linear_response

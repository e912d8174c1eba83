#!/usr/bin/env bash
# granmod import and export-vtk as a LAMMPS user runs them: LAMMPS's own files (data/, written by
# make_fixture.lmp) in, a balanced packing out, the ladder on it, ParaView files of it; and bad
# input refused with status 2, nothing written.
set -u
granmod=$1
data=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/data
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"

# The dump with its contacts: LAMMPS's virial pressure, as read (the springs carry LAMMPS's forces).
"$granmod" import "$data/lammps_atoms.dump" --contacts "$data/lammps_contacts.dump" --friction 0.3 \
  --out "$work/as_read.json" --format json >"$work/as_read.out" || fail "import of the dump: status $?"
lammps_p=$(awk 'NR == 2 {print $3}' "$data/lammps_thermo.txt")
/usr/bin/python3 - "$work/as_read.out" "$lammps_p" <<'PY' || fail "import: pressure or springs"
import json, sys
out = json.load(open(sys.argv[1])); p = float(sys.argv[2])
assert abs(out["as_read"]["pressure"] - p) < 1e-10 * p, (out["as_read"]["pressure"], p)
c = out["contacts"]
assert c["springs"] == c["touching"] == c["entries"] > 0 and c["beyond_coulomb"] == 0, c
assert c["largest_normal_force_difference"] < 1e-10, c
assert out["as_read"]["balanced"] is False  # LAMMPS stopped before 1e-4
PY

# The data file (no tangential forces), relaxed at its cell: balanced, then the ladder and pictures.
"$granmod" import "$data/lammps_packing.data" --friction 0.3 --relax --out "$work/relaxed.json" \
  >"$work/relaxed.out" || fail "import --relax: status $?"
grep -q "NOT in static balance" "$work/relaxed.out" || fail "import: the state as read is not said to be out of balance"
grep -q "balanced; moved at most" "$work/relaxed.out" || fail "import --relax: not balanced ($(cat "$work/relaxed.out"))"
"$granmod" probe "$work/relaxed.json" --ladder --quiet >"$work/ladder.out" || fail "probe --ladder on the import: status $?"
grep -q "linear_response" "$work/ladder.out" || fail "ladder: no linear_response rung"
"$granmod" export-vtk "$work/relaxed.json" --out "$work/vtk" >/dev/null || fail "export-vtk: status $?"
/usr/bin/python3 "$here/check_vtk.py" "$work/relaxed.json" "$work/vtk" relaxed || fail "export-vtk: the files"

"$granmod" probe "$work/relaxed.json" --mode shear --vtk "$work/probe_vtk" >"$work/probe.out" \
  || fail "probe --vtk: status $?"
/usr/bin/python3 - "$work/probe_vtk" <<'PY' || fail "probe --vtk: the files"
import sys, xml.etree.ElementTree as ET
folder = sys.argv[1]
steps = ET.parse(f"{folder}/relaxed_probe.pvd").getroot().findall("Collection/DataSet")
assert sorted({d.get("timestep") for d in steps}) == ["0", "1", "2"] and len(steps) == 9, steps
for state in "FB":
    names = [a.get("Name") for a in ET.parse(f"{folder}/relaxed_{state}_particles.vtp").getroot().find("PolyData/Piece/PointData")]
    assert "displacement" in names and "non_affine_displacement" in names, names
PY
expect_usage_error --vtk probe "$work/relaxed.json" --linear --vtk "$work/probe_vtk"

# To a pressure: the stress-controlled relaxation.
"$granmod" import "$data/lammps_scaled.dump" --friction 0.3 --p0 1e6 --out "$work/p0.json" --format json \
  >"$work/p0.out" || fail "import --p0: status $?"
/usr/bin/python3 -c "
import json, sys; r = json.load(open('$work/p0.out'))['relaxed']
assert abs(r['pressure'] - 1e6) <= 1e-3 * 1e6 and r['unbalanced_force_ratio'] <= 1e-4, r" || fail "import --p0: not at 1 MPa"
# Frictionless, by the enthalpy minimiser: the same tolerances, and it says which relaxation ran.
"$granmod" import "$data/lammps_scaled.dump" --friction 0 --p0 1e6 --out "$work/p0_frictionless.json" --format json \
  >"$work/p0f.out" || fail "import --friction 0 --p0: status $?"
/usr/bin/python3 -c "
import json, sys; o = json.load(open('$work/p0f.out')); r = o['relaxed']
assert o['relaxation']['kind'] == 'enthalpy minimised under p0' and o['relaxation']['converged'], o['relaxation']
assert abs(r['pressure'] - 1e6) <= 1e-3 * 1e6 and r['deviatoric_over_p'] <= 1e-3 and r['unbalanced_force_ratio'] <= 1e-4, r" \
  || fail "import --friction 0 --p0: not balanced at 1 MPa"

# A YADE-style table.
printf '#format x_y_z_r\n0.0001 0.0001 0.0001 0.0001\n0.0005 0.0005 0.0005 0.0001\n' >"$work/yade.txt"
"$granmod" import "$work/yade.txt" --cell 0.001,0.001,0.001 --friction 0 --out "$work/yade.json" >/dev/null \
  || fail "import of a table: status $?"

# A writer killed mid-write leaves OUT.tmp.<pid>; the next writer of OUT removes it (only if that
# process is gone: this shell's own pid stays).
touch "$work/yade.json.tmp.999999999" "$work/yade.json.tmp.$$"
"$granmod" import "$work/yade.txt" --cell 0.001,0.001,0.001 --friction 0 --out "$work/yade.json" >/dev/null 2>&1
[ -e "$work/yade.json.tmp.999999999" ] && fail "an orphaned temporary survived the next write"
[ -e "$work/yade.json.tmp.$$" ] || fail "a running process's temporary was removed"


# Bad input: status 2, one line naming the option or file, nothing written.
expect_usage_error --friction import "$data/lammps_packing.data" --out "$work/bad.json"
expect_usage_error --units import "$data/lammps_packing.data" --friction 0.3 --units lj --out "$work/bad.json"
expect_usage_error --timestep import "$data/lammps_packing.data" --friction 0.3 --timestep 5 --out "$work/bad.json"
expect_usage_error --cell import "$data/lammps_packing.data" --friction 0.3 --cell 1,1,1 --out "$work/bad.json"
expect_usage_error --cell import "$work/yade.txt" --friction 0 --out "$work/bad.json"
expect_usage_error --contact-columns import "$data/lammps_packing.data" --friction 0.3 --contact-columns a,b \
  --out "$work/bad.json"
expect_usage_error --friction import "$data/lammps_packing.data" --friction -1 --out "$work/bad.json"
expect_usage_error "no snapshot at timestep 3" import "$data/lammps_atoms.dump" --friction 0.3 --timestep 3 \
  --out "$work/bad.json"
printf 'LAMMPS data file\n\n2 atoms\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # atomic\n\n1 1 0 0 0\n2 1 .5 .5 .5\n' \
  >"$work/atomic.data"
expect_usage_error "atomic.data:9: Atoms: atom style 'atomic'" import "$work/atomic.data" --friction 0 --out "$work/bad.json"
expect_usage_error "not a dump local file" import "$data/lammps_atoms.dump" --contacts "$data/lammps_atoms.dump" --friction 0.3 \
  --out "$work/bad.json" 2>/dev/null
[ -e "$work/bad.json" ] && fail "a refused import wrote its --out"
expect_usage_error --strain export-lammps "$work/relaxed.json" --out "$work/deck" --strain 1e-5
expect_usage_error --probe export-lammps "$work/relaxed.json" --out "$work/deck" --probe tensor
expect_usage_error --strain export-lammps "$work/relaxed.json" --out "$work/deck" --probe shear --strain 0.5
expect_usage_error probe.json import-probe "$work/nonexistent"
expect_usage_error nonexistent export-vtk "$work/nonexistent.json" --out "$work/vtk2"
# A dump with no radius column (dump atom: id type xs ys zs): the diameter given apart.
awk '/^ITEM: ATOMS/ {print "ITEM: ATOMS id type xs ys zs"; atoms = 1; next}
     /^ITEM:/ {atoms = 0} atoms {print $1, $2, $3, $4, $5; next} {print}' "$data/lammps_scaled.dump" >"$work/atom.dump"
expect_usage_error "--diameter D" import "$work/atom.dump" --friction 0.3 --out "$work/atom.json"
expect_usage_error "a diameter given beside it is refused" import "$data/lammps_scaled.dump" --friction 0.3 \
  --diameter 2e-4 --out "$work/atom.json"
expect_usage_error "diameter: only for a LAMMPS dump" import "$data/lammps_packing.data" --friction 0.3 \
  --diameter 2e-4 --out "$work/atom.json"
"$granmod" import "$work/atom.dump" --friction 0.3 --diameter 2e-4 --out "$work/atom.json" >/dev/null \
  || fail "import of a dump without radii: status $?"
"$granmod" import "$data/lammps_scaled.dump" --friction 0.3 --out "$work/scaled.json" >/dev/null \
  || fail "import of the scaled dump: status $?"
/usr/bin/python3 - "$work" <<'PY' || fail "a dump without radii and --diameter: not the dump with its diameters"
import json, sys
work = sys.argv[1]
a, b = (json.load(open(f"{work}/{name}.json")) for name in ("atom", "scaled"))
assert a["particles"]["radius"] == b["particles"]["radius"] and a["particles"]["x"] == b["particles"]["x"]
assert a["cell"] == b["cell"]
PY
# export-xyz then import: the same particles and cell; --timestep and a bad format refused.
"$granmod" export-xyz "$work/relaxed.json" --out "$work/relaxed.xyz" >/dev/null || fail "export-xyz: status $?"
"$granmod" import "$work/relaxed.xyz" --friction 0.3 --out "$work/from_xyz.json" >/dev/null \
  || fail "import of an extended XYZ file: status $?"
/usr/bin/python3 - "$work" <<'PY' || fail "export-xyz then import: not the same particles"
import json, sys
work = sys.argv[1]
a, b = (json.load(open(f"{work}/{name}.json")) for name in ("relaxed", "from_xyz"))
for key in ("id", "radius", "vx", "wz"):
    assert a["particles"][key] == b["particles"][key], key
assert a["cell"]["lattice_rows"] == b["cell"]["lattice_rows"]
# Positions: the file's, or (one just outside the cell) its image inside, to round-off.
edge = a["cell"]["lattice_rows"][0][0]
for key in ("x", "y", "z"):
    for u, v in zip(a["particles"][key], b["particles"][key]):
        assert abs(u - v) < 1e-15 * edge or abs(abs(u - v) - edge) < 1e-12 * edge, (key, u, v)
PY
expect_usage_error "--timestep: for LAMMPS dumps" import "$work/relaxed.xyz" --friction 0.3 --timestep 5 \
  --out "$work/bad.json"
expect_usage_error "--out: " export-xyz "$work/relaxed.json" --out /nonexistent/folder/p.xyz
finish import

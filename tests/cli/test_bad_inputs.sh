#!/usr/bin/env bash
# Every command and reader against bad input, from one table: each case must exit 2 with empty
# stdout and one stderr line naming the argument or file (WORD), and leave no output file behind.
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
data=$(cd "$(dirname "${BASH_SOURCE[0]}")/../interop/data" && pwd)
w=$work

# Inputs the cases refer to.
"$granmod" pack --n 40 --p0 1e5 --mu-prep 0.3 --out "$w/p.json" --quiet >/dev/null || fail "pack: status $?"
printf 'force\n0.5\n0.7\n0.2\n0.4\n0.6\n' >"$w/f.csv"
/usr/bin/python3 - "$w" <<'PY'
import json, sys
w = sys.argv[1]
good = json.load(open(f"{w}/p.json"))
def variant(name, edit):
    d = json.loads(json.dumps(good)); edit(d); json.dump(d, open(f"{w}/{name}.json", "w"))
json.dump([1, 2], open(f"{w}/array.json", "w"))
json.dump("packing", open(f"{w}/string.json", "w"))
variant("version_text", lambda d: d.update(version="1"))
variant("version_2", lambda d: d.update(version=2))
variant("negative_friction", lambda d: d["contact_parameters"].update(friction=-0.3))
variant("huge_friction", lambda d: d["contact_parameters"].update(friction=1e300))
variant("negative_damping", lambda d: d["contact_parameters"].update(normal_damping_ratio=-1))
variant("index_minus_one", lambda d: d["contacts"]["first"].__setitem__(0, -1))
variant("index_fraction", lambda d: d["contacts"]["first"].__setitem__(0, 1.5))
variant("self_contact", lambda d: d["contacts"]["second"].__setitem__(0, d["contacts"]["first"][0]))
variant("huge_spring", lambda d: d["contacts"]["tangential_x"].__setitem__(0, 1e300))
variant("negative_radius", lambda d: d["particles"]["radius"].__setitem__(0, -1e-4))
variant("repeated_id", lambda d: d["particles"]["id"].__setitem__(1, d["particles"]["id"][0]))
variant("short_column", lambda d: d["particles"]["x"].pop())
def far_pair(d):
    c = d["contacts"]; p = d["particles"]
    # a spring between the first particle and the one farthest from it
    far = max(range(len(p["x"])), key=lambda k: (p["x"][k] - p["x"][0])**2 + (p["y"][k] - p["y"][0])**2)
    c["second"][0] = far if far != c["first"][0] else 1
variant("far_spring", far_pair)
def crushed(d):
    p = d["particles"]; p["x"][1], p["y"][1], p["z"][1] = p["x"][0] + 1e-6, p["y"][0], p["z"][0]
variant("overlapping", crushed)
def crushed_alone(d):
    crushed(d)
    for key in d["contacts"]: d["contacts"][key] = []
variant("overlapping_no_springs", crushed_alone)
variant("tiny_radius", lambda d: d["particles"]["radius"].__setitem__(0, 1e-300))
open(f"{w}/not_json.json", "w").write("{ not json")
PY
printf 'LAMMPS data file\n\n2 atoms\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # atomic\n\n1 1 0 0 0\n2 1 .5 .5 .5\n' >"$w/atomic.data"
printf 'x y z r\n0.1 0.1 0.1 0.1\n' >"$w/table.txt"
printf '0.1 0.1 0.1 0.1 7\n' >"$w/table5.txt"
# The contacts dump with one tangential force far past any Coulomb cone (line 11: the first row).
sed '11s/^\([0-9]* [0-9]* [^ ]*\) [^ ]*/\1 1e6/' "$data/lammps_contacts.dump" >"$w/huge_tangential.dump"
mkdir -p "$w/sweep_out/sweep.csv" "$w/ck.json.checkpoint"
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n5\nITEM: ENTRIES c_f[1]\n0.1\n0.2\n' >"$w/short.dump"
printf '\xEF\xBB\xBFforce,x\n"0.5",1\n' >"$w/bom.csv"
printf 'force\n0.5\n-0.2\n' >"$w/negative.csv"
printf 'force\n0.5\nnan\n' >"$w/nan.csv"
mkdir -p "$w/folder"
: >"$w/empty.txt"
head -c 3000 /dev/urandom | tr -d '\n' | tr '\000' '\001' >"$w/junk.bin"; printf '\000' >>"$w/junk.bin"
/usr/bin/python3 - "$w" <<'PY'
import json, sys
w = sys.argv[1]
base = {"format": "granmod-theory-refit", "version": 1, "form": "scaling", "terms": ["1", "Z-4"], "stiffness_ratio": 0.5,
        "bulk": {"coefficients": [30.0, 10.0]}, "shear": {"coefficients": [10.0, 5.0]},
        "range": {"Z_star": [4.5, 6.5], "p0": [5e4, 1e7], "mu_prep": [0, 1]}}
def refit(name, edit):
    d = json.loads(json.dumps(base)); edit(d); json.dump(d, open(f"{w}/{name}.json", "w"))
refit("refit_ok", lambda d: None)
refit("refit_huge", lambda d: d["bulk"].update(coefficients=[1e308, 1e308]))
refit("refit_negated", lambda d: d["bulk"].update(coefficients=[-30.0, -10.0]))
refit("refit_zero_shear", lambda d: d["shear"].update(coefficients=[0.0, 0.0]))
import os
probe = {"mode": "volume", "strain": 1e-5, "tolerance": 1e-4, "shear_modulus": 29e9, "poisson": 0.2, "density": 2500}
def deck(name, document):
    os.makedirs(f"{w}/{name}", exist_ok=True); json.dump(document, open(f"{w}/{name}/probe.json", "w"))
deck("probe_array", [1, 2])
deck("probe_string", "volume")
deck("probe_strain_0", dict(probe, strain=0))
deck("probe_strain_text", dict(probe, strain="1e-5"))
deck("probe_no_modulus", {k: v for k, v in probe.items() if k != "shear_modulus"})
deck("probe_mode_twist", dict(probe, mode="twist"))
row = {"modulus_scale_Pa": 1e6, "Z_star": 5.5, "bulk_Pa": 3e7, "shear_12_Pa": 1e7, "stiffness_ratio": 0.89, "p0_Pa": 1e5,
       "mu_prep": 0.3, "seed": 1}
for name, edit in (("seed_minus", {"seed": -1}), ("seed_fraction", {"seed": 1.5}), ("seed_huge", {"seed": 1e300}),
                   ("p0_minus", {"p0_Pa": -1}), ("mu_minus", {"mu_prep": -1})):
    os.makedirs(f"{w}/sweep_{name}/points", exist_ok=True)
    json.dump({"row": dict(row, **edit)}, open(f"{w}/sweep_{name}/points/a.json", "w"))
PY

# WORD<TAB>ARGS: WORD must appear in the one line on stderr; OUT (if an --out is named) must not exist after.
cases=$(cat <<EOF
--z	predict --z 3
--z	predict --z abc
--z	predict --z 4:7:0
--z	predict --z 7:4:0.5
--p0	predict --p0 -1
--p0	predict --p0 1e300
--p0	predict --p0 1e-300
--z x --p0	predict --z 4:7:3e-6 --p0 1e5:2e5:0.1
--phi	predict --phi 1.2
--poisson	predict --poisson 0.7
--shear-modulus	predict --shear-modulus 0
--diameter	predict --diameter -1
--forces	predict --forces gamma:-1
--format	predict --format xml
--bulk-bracket	predict --bulk-bracket other
--rattler-fraction	predict --rattler-fraction 1.5
--models	fit-forces $w/f.csv --models gamma,gamma
--models	fit-forces $w/f.csv --models cauchy
$w/folder	fit-forces $w/folder
nonexistent	fit-forces $w/nonexistent.csv
negative force	fit-forces $w/negative.csv
not a finite number	fit-forces $w/nan.csv
NUMBER OF ENTRIES	fit-forces $w/short.dump
--column	fit-forces $w/f.csv --column speed
--column	fit-forces $w/bom.csv --column 3
--n	pack --n 5 --p0 1e5 --mu-prep 0 --out $w/out.json
--n	pack --n 2.5 --p0 1e5 --mu-prep 0 --out $w/out.json
--p0	pack --n 40 --p0 1e9 --mu-prep 0 --out $w/out.json
--p0	pack --n 40 --p0 0 --mu-prep 0 --out $w/out.json
--mu-prep	pack --n 40 --p0 1e5 --mu-prep -1 --out $w/out.json
--mu-prep	pack --n 40 --p0 1e5 --out $w/out.json
--mu-prep	pack --n 40 --p0 1e5 --mu-prep 1e3 --out $w/out.json
--mu-prep	sweep --mu-prep 200 --out $w/sweep
--phi0	pack --n 40 --p0 1e5 --mu-prep 0 --phi0 0.6 --out $w/out.json
--threads	pack --n 40 --p0 1e5 --mu-prep 0 --threads 0 --out $w/out.json
--out	pack --n 40 --p0 1e5 --mu-prep 0 --out $w/missing_folder/out.json
--out	pack --n 40 --p0 1e5 --mu-prep 0
nonexistent	pack --from $w/nonexistent.json --p0 1e5 --mu-prep 0 --out $w/out.json
--resume	pack --from $w/p.json --p0 1e6 --mu-prep 0.3 --resume --out $w/out.json
--steps	advance $w/p.json --out $w/out.json
--steps	advance $w/p.json --steps 0 --out $w/out.json
--dt	advance $w/p.json --steps 10 --dt -1 --out $w/out.json
--law	advance $w/p.json --steps 10 --law magic --out $w/out.json
array.json	probe $w/array.json
string.json	probe $w/string.json
version_text.json	probe $w/version_text.json
version_2.json	probe $w/version_2.json
not_json.json	probe $w/not_json.json
friction	probe $w/negative_friction.json
friction	advance $w/huge_friction.json --steps 10 --out $w/out.json
friction	export-lammps $w/negative_friction.json --out $w/deck
damping	probe $w/negative_damping.json
index	probe $w/index_minus_one.json
integer	probe $w/index_fraction.json
twice	probe $w/self_contact.json
tangential spring	probe $w/huge_spring.json
radius	probe $w/negative_radius.json
ids	probe $w/repeated_id.json
entries, expected	probe $w/short_column.json
do not touch	probe $w/far_spring.json
overlap	probe $w/overlapping.json
--strain	probe $w/p.json --strain 1e-300
--strain	probe $w/p.json --strain 1e-15
--strain	probe $w/p.json --strain 0.5
--strain	probe $w/p.json --mode tensor --strain 1e-300
--mode	probe $w/p.json --mode twist
--tolerance	probe $w/p.json --tolerance 2
--solver	probe $w/p.json --linear --solver magic
--linear and --ladder	probe $w/p.json --linear --ladder
--vtk	probe $w/p.json --ladder --vtk $w/vtk
--style	export-lammps $w/p.json --out $w/deck --style lj
--steps	export-lammps $w/p.json --out $w/deck --steps 0
--probe	export-lammps $w/p.json --out $w/deck --probe twist
--mu-prep	sweep --mu-prep -1 --out $w/sweep
--p0	sweep --p0 1e5,1e5 --out $w/sweep
--seeds	sweep --seeds 1.5 --out $w/sweep
--p0	sweep --p0 1e9 --out $w/sweep
--n	sweep --n 5 --out $w/sweep
--unbalanced-tolerance	pack --n 40 --p0 1e5 --mu-prep 0 --unbalanced-tolerance 1 --out $w/out.json
--scale	sweep --scale huge --out $w/sweep
--friction	import $w/table.txt --cell 1,1,1 --out $w/out.json
--cell	import $w/table.txt --friction 0 --out $w/out.json
--units	import $data/lammps_packing.data --friction 0 --units lj --out $w/out.json
atomic.data:9	import $w/atomic.data --friction 0 --out $w/out.json
thinner than two diameters	import $w/table.txt --cell 0.3,0.3,0.3 --friction 0 --out $w/out.json
no snapshot	import $data/lammps_atoms.dump --friction 0 --timestep 7 --out $w/out.json
not a dump local	import $data/lammps_atoms.dump --contacts $data/lammps_atoms.dump --friction 0 --out $w/out.json
nonexistent	export-vtk $w/nonexistent.json --out $w/vtk
probe.json	import-probe $w/folder
--brackets	predict --z 5 --brackets $w/refit_huge.json
--brackets	predict --z 5 --brackets $w/refit_negated.json
--brackets	predict --z 5 --brackets $w/refit_zero_shear.json
a folder	predict --z 5 --brackets $w/folder
empty	import $w/empty.txt --friction 0 --out $w/out.json
a folder	import $w/folder --friction 0 --out $w/out.json
NUL byte	import $w/junk.bin --friction 0 --out $w/out.json
NUL byte	fit-forces $w/junk.bin
NUL byte	probe $w/junk.bin
cannot start from	probe $w/overlapping_no_springs.json
cannot start from	advance $w/overlapping_no_springs.json --steps 10 --out $w/out.json
cannot start from	export-vtk $w/overlapping_no_springs.json --out $w/vtk
cannot start from	export-lammps $w/overlapping_no_springs.json --out $w/deck --probe volume
radius of particle 0	probe $w/tiny_radius.json
table5.txt:1: 5 columns	import $w/table5.txt --cell 1,1,1 --friction 0 --out $w/out.json
sweep.csv	sweep --n 40 --mu-prep 0 --p0 1e5 --seeds 1 --out $w/sweep_out
checkpoint	pack --n 40 --p0 1e5 --mu-prep 0 --checkpoint-steps 100 --out $w/ck.json
--strain	export-lammps $w/p.json --out $w/deck --probe volume --strain 1e-300
huge_tangential.dump:11: tangential force	import $data/lammps_atoms.dump --contacts $w/huge_tangential.dump --friction 0.3 --out $w/out.json
--relax	import $data/lammps_packing.data --friction 0 --relax --p0 1e5 --out $w/out.json
--p0	import $data/lammps_packing.data --friction 0 --p0 1e9 --out $w/out.json
'seed'	fit-theory $w/sweep_seed_minus
'seed'	fit-theory $w/sweep_seed_fraction
'seed'	fit-theory $w/sweep_seed_huge
'p0_Pa'	fit-theory $w/sweep_p0_minus
'mu_prep'	fit-theory $w/sweep_mu_minus
not a probe file	import-probe $w/probe_array
not a probe file	import-probe $w/probe_string
'strain' is 0	import-probe $w/probe_strain_0
'strain' must be a number	import-probe $w/probe_strain_text
'shear_modulus' must be a number	import-probe $w/probe_no_modulus
'mode'	import-probe $w/probe_mode_twist
EOF
)
count=0
while IFS=$'\t' read -r word args; do
  [ -z "$word" ] && continue
  count=$((count + 1))
  read -ra argv <<<"$args"
  expect_usage_error "$word" "${argv[@]}"
  for f in "$w/out.json" "$w/deck/in.granmod" "$w/vtk/p_particles.vtp"; do
    [ -e "$f" ] && { fail "$args: left $f behind"; rm -rf "$f"; }
  done
done <<<"$cases"
# An option given an empty value is refused, not read as absent (the table's words cannot hold '').
expect_usage_error "--vtk: given an empty value" probe "$w/p.json" --vtk ''
expect_usage_error "--out: given an empty value" pack --n 40 --p0 1e5 --mu-prep 0 --out ''
expect_usage_error "--column: given an empty value" fit-forces "$w/f.csv" --column ''
expect_usage_error "--p0: given an empty value" predict --p0 ''
count=$((count + 4))
echo "bad inputs tried: $count"
[ "$count" -ge 60 ] || fail "only $count cases"

# Write errors are errors, and the target is untouched: a device is never replaced by a file, a
# full disk fails the command, a file-size limit (EFBIG, as ENOSPC would) leaves no file.
if [ -c /dev/full ]; then
  expect_usage_error "not a regular file" pack --n 40 --p0 1e5 --mu-prep 0 --out /dev/full
  [ -c /dev/full ] || fail "pack --out /dev/full replaced the device"
  "$granmod" predict --z 5 --format csv >/dev/full 2>"$w/err"; status=$?
  [ "$status" -eq 1 ] || fail "predict >/dev/full: status $status, expected 1"
  grep -q "standard output" "$w/err" || fail "predict >/dev/full: $(cat "$w/err")"
fi
(trap '' XFSZ; ulimit -f 8; "$granmod" pack --n 200 --p0 1e5 --mu-prep 0 --out "$w/big.json" --quiet >/dev/null 2>"$w/err")
status=$?
[ "$status" -ne 0 ] || fail "pack past the file-size limit: status 0"
ls "$w"/big.json* >/dev/null 2>&1 && fail "pack past the file-size limit left $(ls "$w"/big.json*)"
finish bad_inputs

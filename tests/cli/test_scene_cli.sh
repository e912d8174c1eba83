#!/usr/bin/env bash
# The scene's grains on the command line (issue 43): --material and --sizes for pack and sweep.
# Bad values give status 2 and one line naming the flag (or FILE:LINE); the packings hold the
# sizes asked for, checked here from the files' own radii, and record them in their provenance.
# Usage: test_scene_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

out=(--mu-prep 0 --out "$work/x.json")
expect_usage_error "--material: must be one of glass, steel, quartz" pack --n 100 --material granite "${out[@]}"
expect_usage_error "--sizes" pack --n 100 --sizes blob "${out[@]}"
expect_usage_error "--size-ratio: only with sizes two" pack --n 100 --size-ratio 2 "${out[@]}"
expect_usage_error "--size-ratio: must be in [1, 10]" pack --n 100 --sizes two --size-ratio 20 "${out[@]}"
expect_usage_error "--large-fraction: must be in [0, 1]" pack --n 100 --sizes two --large-fraction 2 "${out[@]}"
expect_usage_error "--size-width: must be in [0, 1)" pack --n 100 --sizes uniform --size-width 1 "${out[@]}"
expect_usage_error "--size-truncation" pack --n 100 --sizes lognormal --size-truncation 9 "${out[@]}"
expect_usage_error "--n: must be at least" pack --n 20 --sizes two --size-ratio 3 "${out[@]}"
expect_usage_error "--poisson" pack --n 100 --poisson 0.6 "${out[@]}"
expect_usage_error "--shear-modulus" pack --n 100 --shear-modulus -1 "${out[@]}"
expect_usage_error "--density: must be in (0, 1e5]" pack --n 100 --density 0 "${out[@]}"
expect_usage_error "--diameter: must be in" pack --n 100 --diameter 0 "${out[@]}"
printf '1e-4\n1.2e-4\n' >"$work/two.txt"
expect_usage_error "--diameter: only with sizes other than file" pack --radii "$work/two.txt" --diameter 1e-4 "${out[@]}"
expect_usage_error "--n: must equal the count of radii (2)" pack --n 100 --radii "$work/two.txt" "${out[@]}"
expect_usage_error "--radii: only with --sizes file" pack --n 100 --sizes two --radii "$work/r.txt" "${out[@]}"
expect_usage_error "--sizes: file needs the radii" pack --n 100 --sizes file "${out[@]}"
expect_usage_error "cannot read" pack --radii "$work/missing.txt" "${out[@]}"
printf '# radii in m\n1e-4\n1e-4 # a comment\nten\n' >"$work/bad.txt"
expect_usage_error "bad.txt:4" pack --radii "$work/bad.txt" "${out[@]}"
printf '1e-4\n-1e-4\n' >"$work/negative.txt"
expect_usage_error "negative.txt:2" pack --radii "$work/negative.txt" "${out[@]}"
[ ! -e "$work/x.json" ] || fail "a refused pack wrote its output"

# A file of 150 radii in three sizes (YADE and LAMMPS users' own), and --n left to it.
/usr/bin/python3 -c "
for i in range(150): print([0.8e-4, 1e-4, 1.3e-4][i % 3])" >"$work/radii.txt"
"$granmod" pack --radii "$work/radii.txt" --p0 1e5 --mu-prep 0 --seed 3 --out "$work/listed.json" >/dev/null \
  || fail "pack --radii failed"
"$granmod" pack --n 300 --p0 1e5 --mu-prep 0.3 --material steel --sizes lognormal --size-width 0.2 \
  --diameter 3e-4 --seed 2 --out "$work/steel.json" --format json >"$work/steel_summary.json" || fail "pack steel failed"
expect_usage_error "--from: the packing's own sizes" pack --from "$work/listed.json" --sizes two --p0 2e5 \
  --mu-prep 0 --out "$work/y.json"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, math, sys
work = sys.argv[1]
listed = json.load(open(f"{work}/listed.json"))
radii = sorted(listed["particles"]["radius"])
assert radii == sorted([0.8e-4, 1e-4, 1.3e-4][i % 3] for i in range(150)), "the file's radii"
sizes = listed["provenance"]["result"]["parameters"]["sizes"]
assert sizes["kind"] == "listed" and abs(sizes["mean_diameter"] / (2 * 1.0333333333333333e-4) - 1) < 1e-12, sizes
steel = json.load(open(f"{work}/steel.json"))
material = steel["material"]
assert material["shear_modulus"] == 210e9 / 2.6 and material["poisson"] == 0.3 and material["density"] == 7850
params = json.load(open(f"{work}/steel_summary.json"))["parameters"]
assert params["material"]["name"] == "steel" and params["sizes"]["kind"] == "lognormal", params
# ln d within 2 standard deviations of its mean (the default truncation): sigma^2 = ln(1 + 0.2^2).
sigma = math.sqrt(math.log1p(0.04)); mu = math.log(3e-4) - sigma ** 2 / 2
d = [2 * r for r in steel["particles"]["radius"]]
z = [(math.log(x) - mu) / sigma for x in d]
assert max(abs(v) for v in z) <= 2 + 1e-9, max(abs(v) for v in z)
assert max(z) > 1.5 and min(z) < -1.5, (min(z), max(z))  # the spread is there
assert abs(sum(d) / len(d) / 3e-4 - 1) < 0.05
PY

# The frictionless probe: translations only (3 per non-rattler, less the 3 held), normal forces only.
expect_usage_error "--law" probe "$work/listed.json" --law sticky
expect_usage_error "--tangential-turning: a frictionless probe" probe "$work/listed.json" --linear --law frictionless \
  --tangential-turning
"$granmod" probe "$work/listed.json" --linear --law frictionless --format json >"$work/linear.json" \
  || fail "probe --linear --law frictionless failed"
"$granmod" probe "$work/listed.json" --mode shear --law frictionless --format json >"$work/shear.json" \
  || fail "probe --law frictionless failed"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
linear = json.load(open(f"{work}/linear.json"))
assert linear["rotations"] is False
assert linear["degrees_of_freedom"] == 3 * (150 - linear["rattlers_removed"]) - 3, linear["degrees_of_freedom"]
shear = json.load(open(f"{work}/shear.json"))
assert shear["parameters"]["law"] == "frictionless" and shear["parameters"]["friction"].startswith("frictionless")
# Near isostaticity the frictionless shear modulus is a small part of the bulk modulus.
assert 0 < shear["modulus"] < 0.2 * linear["bulk"], (shear["modulus"], linear["bulk"])
PY

# sweep: the scene in the folder's settings and passed on to an array's tasks.
"$granmod" sweep --n 120 --mu-prep 0 --p0 1e5 --seeds 1 --sizes two --size-ratio 2 --no-ladder --quiet \
  --out "$work/sweep" >/dev/null || fail "sweep --sizes two failed"
"$granmod" sweep --n 120 --mu-prep 0 --p0 1e5 --seeds 1 --sizes two --size-ratio 2 --no-ladder --quiet \
  --submit script --out "$work/sweep" >/dev/null || fail "sweep --submit script failed"
grep -q -- "'--sizes' 'two' '--size-ratio' '2'" "$work/sweep/slurm/sweep.sbatch" || fail "the array's tasks lose the scene"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
settings = json.load(open(f"{work}/sweep/sweep.json"))["settings"]
assert settings["scene"]["sizes"]["kind"] == "two" and settings["scene"]["sizes"]["size_ratio"] == 2, settings
point = json.load(open(f"{work}/sweep/points/mu_0_p0_1e+05_seed_1.json"))
assert point["settings"] == settings
PY

# Two files of radii are two scenes: one sweep folder does not mix them (the same radii in
# another order are the same scene: the gas places them largest first).
/usr/bin/python3 -c "
for i in range(150): print([0.8e-4, 1e-4, 1.3e-4][(i + 1) % 3])" >"$work/shuffled.txt"
/usr/bin/python3 -c "
for i in range(150): print(1.0001e-4 if i == 1 else [0.8e-4, 1e-4, 1.3e-4][i % 3])" >"$work/other.txt"
"$granmod" sweep --radii "$work/radii.txt" --mu-prep 0 --p0 1e5 --seeds 1 --no-ladder --quiet --out "$work/listed_sweep" \
  >/dev/null || fail "sweep --radii failed"
expect_usage_error "made with other settings" sweep --radii "$work/other.txt" --mu-prep 0 --p0 1e5 --seeds 1 \
  --no-ladder --quiet --out "$work/listed_sweep"

# A scene file: its keys are the flags' names, the flags given override it, paths are relative to it.
mkdir -p "$work/scenes"
cp "$work/radii.txt" "$work/scenes/radii.txt"
cat >"$work/scenes/steel.toml" <<'TOML'
[material]
preset = "steel"
density = 7800

[sizes]
kind = "two"
size_ratio = 1.4

[preparation]
n = 300
p0 = 2e5
mu_prep = 0
seed = 4

[probe]
law = "frictionless"

[sweep]
seeds = [1, 2]
TOML
"$granmod" pack --scene "$work/scenes/steel.toml" --n 160 --out "$work/scene.json" --format json >"$work/scene_summary.json" \
  || fail "pack --scene failed"
"$granmod" probe "$work/scene.json" --scene "$work/scenes/steel.toml" --linear --format json >"$work/scene_linear.json" \
  || fail "probe --scene failed"
printf '[sizes]\nradii = "radii.txt"\n[preparation]\nmu_prep = 0\n' >"$work/scenes/listed.toml"
"$granmod" pack --scene "$work/scenes/listed.toml" --out "$work/scene_listed.json" >/dev/null \
  || fail "pack --scene with a radii file beside it failed"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
summary = json.load(open(f"{work}/scene_summary.json"))
parameters = summary["parameters"]
assert parameters["n"] == 160 and parameters["p0"] == 2e5 and parameters["seed"] == 4, parameters  # --n wins
assert parameters["material"]["name"] == "custom" and parameters["material"]["density"] == 7800, parameters
assert parameters["material"]["shear_modulus"] == 210e9 / 2.6 and parameters["sizes"]["size_ratio"] == 1.4
assert json.load(open(f"{work}/scene_linear.json"))["parameters"]["law"] == "frictionless"
# The scene file is named in every output's provenance.
steel = f"{work}/scenes/steel.toml"
assert parameters["scene_file"] == steel
assert json.load(open(f"{work}/scene.json"))["provenance"]["result"]["parameters"]["scene_file"] == steel
assert json.load(open(f"{work}/scene_linear.json"))["parameters"]["scene_file"] == steel
assert len(json.load(open(f"{work}/scene_listed.json"))["particles"]["radius"]) == 150
PY
# predict takes the material too (its constants, by name or from a scene file).
"$granmod" predict --z 6 --material steel --format json >"$work/predict_steel.json" || fail "predict --material failed"
"$granmod" predict --z 6 --shear-modulus 80769230769.23077 --poisson 0.3 --format json >"$work/predict_numbers.json" \
  || fail "predict --shear-modulus failed"
"$granmod" predict --z 6 --scene "$work/scenes/steel.toml" --format json >"$work/predict_scene.json" \
  || fail "predict --scene failed"
expect_usage_error "--material: must be one of" predict --material granite
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
named, numbers, scene = (json.load(open(f"{work}/predict_{k}.json")) for k in ("steel", "numbers", "scene"))
strip = lambda d: {k: v for k, v in d.items() if k != "inputs"}
assert strip(named) == strip(numbers), "--material steel is its constants"
assert scene["inputs"]["p0"] == 2e5 and scene["inputs"]["shear_modulus"] == 210e9 / 2.6, scene["inputs"]
assert scene["inputs"]["scene_file"].endswith("scenes/steel.toml") and "scene_file" not in named["inputs"]
PY
printf '[sizes]\nsize_ration = 2\n' >"$work/scenes/typo.toml"
expect_usage_error "typo.toml:2: key 'sizes.size_ration'" pack --scene "$work/scenes/typo.toml" --out "$work/x.json"
printf '[sizes\n' >"$work/scenes/broken.toml"
expect_usage_error "broken.toml:1" pack --scene "$work/scenes/broken.toml" --out "$work/x.json"
printf '[preparation]\nn = true\n' >"$work/scenes/flag.toml"
expect_usage_error "takes a value, not true or false" pack --scene "$work/scenes/flag.toml" --out "$work/x.json"
expect_usage_error "--scene: needs a file" pack --scene
expect_usage_error "cannot read" pack --scene "$work/scenes/missing.toml" --out "$work/x.json"
[ ! -e "$work/x.json" ] || fail "a refused scene wrote its output"

finish "scene CLI"

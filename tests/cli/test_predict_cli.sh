#!/usr/bin/env bash
# granmod predict from the outside: exit codes, one-line errors, empty stdout on bad input,
# JSON shape and the SPEC 6 reference row. Usage: test_predict_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect_usage_error --z predict --z 3.9
expect_usage_error --z predict --z 0
expect_usage_error --z predict --z abc
expect_usage_error --z predict --z nan
expect_usage_error --z predict --z 4:3:0.5
expect_usage_error --phi predict --phi 1.2
expect_usage_error --phi predict --phi 0
expect_usage_error --p0 predict --p0 -5
expect_usage_error --p0 predict --p0 inf
expect_usage_error --p0 predict --p0 1e5x
expect_usage_error --poisson predict --poisson 0.5
expect_usage_error --shear-modulus predict --shear-modulus 0
expect_usage_error --diameter predict --diameter -1
expect_usage_error --forces predict --forces weibull
expect_usage_error --forces predict --forces gamma:0
expect_usage_error --forces predict --forces factor:1.5
expect_usage_error --format predict --format xml
expect_usage_error --rattler-fraction predict --z 5 --rattler-fraction 1
expect_usage_error bogus predict --bogus
expect_usage_error --size-ratio predict --size-ratio 2
expect_usage_error --size-ratio predict --sizes two --size-ratio 11
expect_usage_error --sizes predict --sizes gravel
expect_usage_error --size-width predict --sizes lognormal --size-width 0

# Unequal spheres (SPEC 9): the identical spheres' moduli times the size factor of the pair
# rule n_a n_b l^2, here written out for two sizes; the contact mean force carries p0.
/usr/bin/python3 - "$granmod" <<'PY' || failures=$((failures + 1))
import json, math, subprocess, sys
granmod = sys.argv[1]
def run(*args):
    return json.loads(subprocess.run([granmod, "predict", "--z", "6", "--p0", "1e5", "--format", "json", *args],
                                     check=True, capture_output=True, text=True).stdout)
same, two = run(), run("--sizes", "two", "--size-ratio", "2", "--large-fraction", "0.3")
small = 2e-4 / (0.7 + 0.3 * 2)
d, n = (small, 2 * small), (0.7, 0.3)
pairs = [(n[a] * n[b] * ((d[a] + d[b]) / 2) ** 2, d[a], d[b]) for a in (0, 1) for b in (0, 1)]
total = sum(w for w, _, _ in pairs)
lever = sum(w * (x * y / (2 * (x + y))) ** (1 / 3) * ((x + y) / 2) ** 2 for w, x, y in pairs) / total
length = sum(w * (x + y) / 2 for w, x, y in pairs) / total
cube = sum(k * x ** 3 for k, x in zip(n, d))
s = 4 ** (1 / 3) * lever / (cube ** (2 / 3) * length ** (1 / 3))
assert abs(two["size_factor"] / s - 1) < 1e-12, (two["size_factor"], s)
for kind in ("average_strain", "fluctuation"):
    for modulus in ("bulk", "shear_iso"):
        assert abs(two[kind][modulus] / (s * same[kind][modulus]) - 1) < 1e-12, (kind, modulus)
assert abs(two["contact"]["P_mean"] / (math.pi * cube * 1e5 / (6 * 0.64 * length)) - 1) < 1e-12
assert two["inputs"]["sizes"]["kind"] == "two" and same["size_factor"] == 1
PY

"$granmod" predict --help | grep -q "Pa" || fail "--help does not state units"
"$granmod" predict >/dev/null || fail "predict on defaults failed"

# Extrapolation is allowed only on request, and then warns.
"$granmod" predict --z 3 --extrapolate --format json >"$work/out.json" 2>/dev/null \
  || fail "--extrapolate did not allow Z = 3"

/usr/bin/python3 - "$granmod" <<'PY' || failures=$((failures + 1))
import json, subprocess, sys, csv, io
granmod = sys.argv[1]
def run(*args):
    return subprocess.run([granmod, "predict", *args], check=True, capture_output=True, text=True).stdout
one = json.loads(run("--z", "6", "--p0", "1e6", "--format", "json"))
assert isinstance(one, dict), "one point must be one JSON object"
for key in ("inputs", "contact", "average_strain", "fluctuation", "normalised", "warnings"):
    assert key in one, key
assert one["inputs"]["shear_modulus"] == 29e9 and one["inputs"]["poisson"] == 0.2
# SPEC 6, row Z = 6, p0 = 1 MPa.
assert abs(one["contact"]["K_N"] / 2.0943e5 - 1) < 5e-5, one["contact"]
assert abs(one["fluctuation"]["bulk"] / 371.7e6 - 1) < 1e-3
assert abs(one["fluctuation"]["shear_iso"] / 444.4e6 - 1) < 1e-3
many = json.loads(run("--z", "4:5:0.5", "--p0", "5e4,1e7", "--format", "json"))
assert isinstance(many, list) and len(many) == 6, len(many)
# A measured stiffness factor scales K_N and every modulus by itself over Gamma(4/3).
measured = json.loads(run("--z", "6", "--forces", "factor:0.95", "--format", "json"))
exponential = json.loads(run("--z", "6", "--format", "json"))
assert abs(measured["contact"]["K_N"] / exponential["contact"]["K_N"] - 0.95 / 0.8929795115692492) < 1e-12
rows = list(csv.DictReader(io.StringIO(run("--z", "4,22/3", "--format", "csv"))))
assert len(rows) == 2 and abs(float(rows[1]["Z"]) - 22 / 3) < 1e-15
assert float(rows[0]["bulk_fluctuation_Pa"]) > 0
PY

/usr/bin/python3 - "$work/out.json" <<'PY' || failures=$((failures + 1))
import json, sys
point = json.load(open(sys.argv[1]))
assert point["warnings"] and "extrapolation" in point["warnings"][0], point["warnings"]
PY
echo "predict CLI checks: $failures failed"
[ "$failures" -eq 0 ]

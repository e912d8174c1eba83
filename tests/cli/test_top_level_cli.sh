#!/usr/bin/env bash
# The tool's first word: -V and --version print the version; a word that names no command is
# refused with status 2, one line naming it and the commands there are; no word asks for one.
# "-" is standard input where a file is read and standard output where one is written (the
# messages then on standard error), and refused for folders.
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
for flag in -V --version; do
  out=$("$granmod" "$flag") || fail "$flag: status $?"
  [[ "$out" =~ ^granmod\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "$flag printed '$out'"
done
expect_usage_error "unknown command 'nosuch'" nosuch
expect_usage_error "predict" nosuch --help
expect_usage_error "subcommand" 

# A pipeline: pack to stdout, export-xyz of it from stdin to stdout, import that from stdin.
"$granmod" pack --n 40 --mu-prep 0 --seed 3 --out - 2>"$work/pack.err" >"$work/piped.json" || fail "pack --out -: status $?"
grep -q "phi = " "$work/pack.err" || fail "pack --out -: the summary is not on stderr"
"$granmod" pack --n 40 --mu-prep 0 --seed 3 --out "$work/named.json" >/dev/null || fail "pack --out FILE: status $?"
# The same file but for its wall-clock seconds.
diff <(grep -v wall_seconds "$work/piped.json") <(grep -v wall_seconds "$work/named.json") >/dev/null \
  || fail "pack --out - is not the file pack --out FILE writes"
"$granmod" export-xyz - --out - <"$work/piped.json" 2>/dev/null \
  | "$granmod" import - --friction 0 --out "$work/back.json" >"$work/import.out" || fail "export-xyz | import: status $?"
grep -q "from - (extended XYZ" "$work/import.out" || fail "import -: does not say it read standard input"
/usr/bin/python3 - "$work" <<'PY' || fail "pack | export-xyz | import: not the same particles"
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/{name}.json"))["particles"] for name in ("named", "back"))
assert a["id"] == b["id"] and a["radius"] == b["radius"], "ids, radii"
PY
expect_usage_error "--out: a folder of several files, not standard output" export-vtk "$work/named.json" --out -
expect_usage_error "--out: a folder of point files and tables, not standard output" sweep --out - --n 100
expect_usage_error "--out -: standard output has no checkpoints" pack --out - --checkpoint-steps 100 --mu-prep 0

# --config FILE for any command: its keys set the options, the command line overrides them, and
# a key another command takes is left for it.
/usr/bin/python3 -c "import random; r = random.Random(2); print('\n'.join(str(r.expovariate(1)) for _ in range(300)))" \
  >"$work/forces.txt"
printf '[fit-forces]\nbootstrap = 20\nseed = 3\nformat = "json"\n[pack]\nmu_prep = 0.3\n' >"$work/config.toml"
"$granmod" fit-forces "$work/forces.txt" --config "$work/config.toml" >"$work/fit.json" || fail "fit-forces --config: status $?"
"$granmod" fit-forces "$work/forces.txt" --config "$work/config.toml" --bootstrap 30 >"$work/fit30.json" \
  || fail "fit-forces --config --bootstrap: status $?"
/usr/bin/python3 - "$work" <<'PY' || fail "fit-forces --config: its keys, or the command line over them"
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/{name}.json"))["parameters"] for name in ("fit", "fit30"))
assert a["bootstrap"] == 20 and a["seed"] == 3 and b["bootstrap"] == 30, (a, b)
PY
# Progress in a batch log (stderr not a terminal) only when asked.
"$granmod" fit-forces "$work/forces.txt" --bootstrap 20 --progress 2>"$work/progress.err" >/dev/null
grep -q "^bootstrap 20/20$" "$work/progress.err" || fail "fit-forces --progress: no progress lines in a log"
"$granmod" fit-forces "$work/forces.txt" --bootstrap 20 2>"$work/quiet.err" >/dev/null
[ ! -s "$work/quiet.err" ] || fail "fit-forces: progress in a log without --progress"
printf 'nosuch = 1\n' >"$work/bad.toml"
expect_usage_error "--config: $work/bad.toml:1: key 'nosuch'" export-vtk "$work/named.json" --out "$work/v" --config "$work/bad.toml"
finish "top level"

#!/usr/bin/env bash
# granmod pack --resume: a pack killed (SIGKILL) after it wrote a checkpoint and resumed with
# the same options writes bit for bit the packing of an uninterrupted run (one thread); a
# checkpoint of other options is refused with status 2 and kept; the checkpoint is removed once
# the packing is written.
# Usage: test_pack_resume.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

options=(pack --n 400 --p0 1e5 --mu-prep 0.3 --seed 2 --threads 1 --quiet)
"$granmod" "${options[@]}" --out "$work/whole.json" --checkpoint-seconds 0 >/dev/null || fail "uninterrupted pack failed"
[ -e "$work/whole.json.checkpoint" ] && fail "a pack without checkpoints wrote one"

"$granmod" "${options[@]}" --out "$work/resumed.json" --checkpoint-steps 5000 --checkpoint-seconds 0 >/dev/null &
pid=$!
for _ in $(seq 2000); do  # at most 20 s for the first checkpoint
  [ -e "$work/resumed.json.checkpoint" ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
[ -e "$work/resumed.json.checkpoint" ] || fail "no checkpoint was written before the kill"
[ -e "$work/resumed.json" ] && fail "the pack finished before it was killed: nothing was resumed"
cp "$work/resumed.json.checkpoint" "$work/kept.checkpoint"

# Other options: refused, nothing written, the checkpoint kept.
expect_usage_error "was made with p0 (Pa) 1e+05, not 2e+05" pack --n 400 --p0 2e5 --mu-prep 0.3 --seed 2 --quiet \
  --out "$work/resumed.json" --resume
cmp -s "$work/resumed.json.checkpoint" "$work/kept.checkpoint" || fail "a refused resume changed the checkpoint"
# A damaged checkpoint: refused, naming it.
head -c 1000 "$work/kept.checkpoint" >"$work/cut.json.checkpoint"
expect_usage_error "cut.json.checkpoint: is damaged" "${options[@]}" --out "$work/cut.json" --resume
[ -e "$work/cut.json" ] && fail "a damaged checkpoint's resume wrote the packing"
expect_usage_error "--checkpoint-seconds" "${options[@]}" --out "$work/x.json" --checkpoint-seconds -1
expect_usage_error "--checkpoint-steps" "${options[@]}" --out "$work/x.json" --checkpoint-steps 1.5
[ -e "$work/resumed.json" ] && fail "a refused resume wrote the packing"

"$granmod" "${options[@]}" --out "$work/resumed.json" --checkpoint-steps 5000 --checkpoint-seconds 0 --resume \
  >/dev/null 2>"$work/resume.err" || fail "resumed pack failed: $(cat "$work/resume.err")"
grep -q "resuming from $work/resumed.json.checkpoint at step" "$work/resume.err" || fail "no resume note: $(cat "$work/resume.err")"
[ -e "$work/resumed.json.checkpoint" ] && fail "the checkpoint was not removed after the packing was written"

# Everything but the provenance (wall time, the step resumed at) is the same, as text.
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
whole, resumed = (json.load(open(f"{work}/{name}.json")) for name in ("whole", "resumed"))
w, r = whole.pop("provenance"), resumed.pop("provenance")
assert whole == resumed, "the resumed packing differs"
assert r["result"]["resumed_at_step"] > 0 and w["result"]["resumed_at_step"] == 0
for key in ("steps", "force_evaluations", "outer_iterations", "pressure", "Z"):
    assert w["result"][key] == r["result"][key], key
PY

# Frictionless, killed again and again wherever the clock falls (inside the collapse, the
# stages down, or the relaxation under p0: every stage checkpoints inside its minimisations),
# each run resuming the last checkpoint; the end is the uninterrupted packing.
frictionless=(pack --n 400 --p0 10 --mu-prep 0 --seed 2 --threads 1 --quiet)
"$granmod" "${frictionless[@]}" --out "$work/f_whole.json" >/dev/null || fail "uninterrupted frictionless pack failed"
# Each run is killed a random moment (0-0.2 s, seeded) after it has written a new checkpoint,
# so that the kills land wherever the run then is, on a fast machine or under the sanitizers.
RANDOM=7
for _ in 1 2 3; do
  before=$(cksum <"$work/f.json.checkpoint" 2>/dev/null)
  "$granmod" "${frictionless[@]}" --out "$work/f.json" --checkpoint-steps 700 --resume >/dev/null 2>>"$work/f.err" &
  pid=$!
  for _ in $(seq 6000); do  # at most 60 s for a new checkpoint
    now=$(cksum <"$work/f.json.checkpoint" 2>/dev/null)
    [ -n "$now" ] && [ "$now" != "$before" ] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
  done
  sleep "0.$(printf '%02d' $((RANDOM % 20)))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  [ -e "$work/f.json" ] && break
done
"$granmod" "${frictionless[@]}" --out "$work/f.json" --checkpoint-steps 700 --resume >/dev/null 2>>"$work/f.err" \
  || fail "resumed frictionless pack failed: $(cat "$work/f.err")"
grep -q "resuming from" "$work/f.err" || fail "the frictionless pack was never resumed: $(cat "$work/f.err")"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
whole, resumed = (json.load(open(f"{work}/{name}.json")) for name in ("f_whole", "f"))
whole.pop("provenance"), resumed.pop("provenance")
assert whole == resumed, "the frictionless packing resumed after kills differs"
PY
grep "resuming from" "$work/f.err" | sed 's/^/  /'

# An empty checkpoint is refused and kept; a run that would overwrite another's is refused.
: >"$work/empty.json.checkpoint"
expect_usage_error "is empty" "${options[@]}" --out "$work/empty.json" --resume
[ -e "$work/empty.json.checkpoint" ] || fail "a refused empty checkpoint was removed"
cp "$work/kept.checkpoint" "$work/other.json.checkpoint"
expect_usage_error "pass --resume" "${options[@]}" --out "$work/other.json" --checkpoint-steps 5000
cmp -s "$work/other.json.checkpoint" "$work/kept.checkpoint" || fail "another run's checkpoint was overwritten"
"$granmod" "${options[@]}" --out "$work/other.json" --checkpoint-seconds 0 >/dev/null || fail "pack beside a checkpoint failed"
cmp -s "$work/other.json.checkpoint" "$work/kept.checkpoint" || fail "a run removed a checkpoint it did not consume"

finish pack_resume

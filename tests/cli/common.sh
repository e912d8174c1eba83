# Shared by the CLI test scripts: `source` it after setting `granmod`; it defines `fail` and
# `expect_usage_error`, counts failures in `failures`, and works in a scratch folder `work`.
failures=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_usage_error WORD ARGS...: `granmod ARGS...` exits 2 with nothing on stdout and one
# stderr line that names WORD.
expect_usage_error() {
  local word=$1; shift
  local out err status
  out=$("$granmod" "$@" 2>"$work/err"); status=$?
  err=$(cat "$work/err")
  [ "$status" -eq 2 ] || fail "$*: status $status, expected 2 ($err)"
  [ -z "$out" ] || fail "$*: stdout not empty"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "$*: stderr is not one line: $err"
  case "$err" in *"$word"*) ;; *) fail "$*: stderr does not name '$word': $err" ;; esac
}

# finish NAME: reports the count and exits non-zero when anything failed.
finish() {
  echo "$1 checks: $failures failed"
  [ "$failures" -eq 0 ]
}

# Shared by the apps test scripts: source it, then call
#   fail MESSAGE                          count a failure
#   expect CODE PATTERN -- COMMAND...     run COMMAND; its exit code must be CODE and its stdout+stderr
#                                         must match PATTERN (grep)
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect() {
  local code="$1" pattern="$2"
  shift 3
  local out
  out=$("$@" 2>&1)
  local got=$?
  [ "$got" = "$code" ] || fail "'$*' exited $got, expected $code; output: $(echo "$out" | tail -5)"
  # a here-string, not a pipe: grep -q stops at the first match and under pipefail the writer's SIGPIPE
  # would fail the check at random (it did in CI on a long -printDict)
  grep -q -- "$pattern" <<<"$out" || fail "'$*' output lacks '$pattern': $(echo "$out" | tail -8)"
}

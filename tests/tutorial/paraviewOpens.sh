#!/usr/bin/env bash
# paraviewOpens.sh WORK_DIR: every VTK file the tutorial cases wrote opens in Debian's ParaView 5.11 with
# ParaView's own readers, without an error line, and every sphere file holds spheres. ParaView comes from
# the root that etc/setup/makeParaViewRoot makes (BDEM_PARAVIEW_ROOT, default /var/tmp/pvroot), or a
# pvpython on PATH. Without either the test says so and is reported skipped (exit 77), never passed.
set -uo pipefail
work="$1"
here=$(cd "$(dirname "$0")" && pwd)
root=${BDEM_PARAVIEW_ROOT:-/var/tmp/pvroot}
. "$here/../support/paraview.sh"
paraviewFound "$root"
if [ -x "$root/usr/bin/pvpython" ] && [ -f "$root/.ready" ]; then
  data="$root/tmp/bdemParaviewCheck.$$"
  inside="/tmp/bdemParaviewCheck.$$"
  run() { chroot "$root" pvpython "$inside/paraviewOpens.py" "$inside/cases"; }
elif command -v pvpython >/dev/null; then
  data=$(mktemp -d)
  inside="$data"
  run() { pvpython "$inside/paraviewOpens.py" "$inside/cases"; }
else
  echo "SKIPPED paraviewOpens: no ParaView (make one with etc/setup/makeParaViewRoot, or put pvpython on PATH)"
  exit 77
fi
trap 'rm -rf "$data"' EXIT
mkdir -p "$data/cases"
cp "$here/../support/paraviewOpens.py" "$data/"
for c in "$work"/tutorials/*/; do
  [ -d "$c/stages" ] && cp -r "$c/stages" "$data/cases/$(basename "$c")"
done
[ -n "$(ls "$data/cases")" ] || { echo "FAIL: no tutorial case under $work/tutorials has stages"; exit 1; }
output=$(run 2>&1); status=$?
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
[ "$status" = 0 ] || fail "pvpython exited $status"
errors=$(printf '%s\n' "$output" | grep -E 'ERR\||ERROR|Error' | head -5)
[ -z "$errors" ] || fail "ParaView printed errors: $errors"
expected=$(find "$data/cases" -name '*.vtp' -o -name '*.vtm' -o -name '*.pvd' | wc -l)
opened=$(printf '%s\n' "$output" | grep -c '^OPENED')
[ "$opened" = "$expected" ] || fail "ParaView opened $opened of $expected files"
empty=$(printf '%s\n' "$output" | awk '$1 == "OPENED" && $2 ~ /spheres\.vtp$/ && $3 == 0 {print $2}' | head -3)
[ -z "$empty" ] || fail "ParaView read no spheres from: $empty"
[ "$failures" = 0 ] && echo "paraviewOpens: ParaView opened all $opened files of the tutorial cases"
exit "$failures"

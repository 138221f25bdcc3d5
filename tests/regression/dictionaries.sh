#!/usr/bin/env bash
# dictionaries.sh SOURCE_DIR BIN_DIR: the annotated dictionaries in etc/dictionaries are what the tools
# declare (-printDict); regenerate them with etc/dictionaries/update when a declaration changes.
set -uo pipefail
src="$1" bin="$2"
failures=0
for tool in generateGradation packBed placeSleeper voidSleeper runCyclic pushLateral analyseBreakage; do
  for file in $("$bin/$tool" -help | sed -n 's/^Reads .* the dictionaries\(.*\); writes.*/\1/p'); do
    expected="$src/etc/dictionaries/$(basename "$file")"
    if ! diff -u "$expected" <("$bin/$tool" -printDict "$file") >/dev/null; then
      echo "FAIL: $expected differs from '$tool -printDict $file' (run etc/dictionaries/update)"
      failures=$((failures + 1))
    fi
  done
done
[ "$failures" = 0 ] && echo "etc/dictionaries match the declarations"
exit "$failures"

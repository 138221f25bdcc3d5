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
# every key of every preset in etc/presets is a declared key of the dictionary its section names
declared() { awk '/^\[/ { gsub(/[][ ]/, ""); section = $0; next } /^[A-Za-z]/ { sub(/[ =].*/, ""); print section "." $0 }' "$1"; }
for preset in "$src"/etc/presets/*; do
  awk '/^[[:space:]]*(#|$)/ { next } /^\[/ { gsub(/[][ ]/, ""); section = $0; next } { sub(/[[:space:]]*=.*/, ""); print section, $0 }' \
    "$preset" > /tmp/presetKeys.$$
  while read -r section key; do
    if [ ! -f "$src/etc/dictionaries/$section" ] || ! declared "$src/etc/dictionaries/$section" | grep -xF "$key" >/dev/null; then
      echo "FAIL: $(basename "$preset"): [$section] $key is not a key of etc/dictionaries/$section"
      failures=$((failures + 1))
    fi
  done < /tmp/presetKeys.$$
  rm -f /tmp/presetKeys.$$
done
[ "$failures" = 0 ] && echo "etc/dictionaries match the declarations; every preset key is declared"
exit "$failures"

#!/usr/bin/env bash
# compareCases.sh WORK_DIR: after the four tutorial tests, tutorials/compareCases puts the cases side by
# side: summary.csv has one finite row per case, and the report and the figure-style plots are written.
set -uo pipefail
work="$1"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
cd "$work/tutorials" || exit 1
./compareCases "$work/results" || { echo "FAIL: compareCases exited $?"; exit 1; }
[ "$(tail -n +2 "$work/results/summary.csv" | wc -l)" = 4 ] || fail "summary.csv does not have a row for each of the four cases"
tail -n +2 "$work/results/summary.csv" | grep -qiE '(^|,)(-?nan|-?inf)(,|$)' && fail "summary.csv holds a non-finite value"
[ -s "$work/results/report.md" ] || fail "report.md missing"
if command -v gnuplot >/dev/null; then
  for png in fig8_meanContactForce fig9_settlement fig11a_brokenTotal fig11b_brokenTension fig11c_brokenShear fig12_lateralResistance; do
    [ -s "$work/results/$png.png" ] || fail "$png.png missing"
  done
fi
[ "$failures" = 0 ] && echo "compareCases: all checks passed"
exit "$failures"

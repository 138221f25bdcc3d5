#!/usr/bin/env bash
# runTutorial.sh SOURCE_DIR BIN_DIR CASE: run tutorials/CASE/Allrun -test on a copy of the case and check
# what it wrote: every stage opens with the VTK readers and loads into the engine, CSV tables are
# finite, the packed bed follows the section within one mean particle size and reached equilibrium.
set -uo pipefail
src="$1" bin="$2" name="$3"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$src/tutorials/$name" "$work/$name"
cd "$work/$name" || exit 1
rm -rf stages postProcessing log.*
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

BDEM_DIR="$src" BDEM_BIN="$bin" ./Allrun -test || { echo "FAIL: Allrun -test exited $?"; exit 1; }
for log in log.*; do tail -1 "$log" | grep -qx End || fail "$log does not end with End"; done
for stage in stages/*/; do
  "$bin/checkStage" "$stage" --min-spheres 1 || fail "stage $stage does not read back"
done
for csv in $(find postProcessing -name '*.csv'); do
  head -1 "$csv" | grep -q '\[' || fail "$csv header has no units"
  if tail -n +2 "$csv" | grep -qiE '(^|,)(-?nan|-?inf)(,|$)'; then
    # an empty profile bin or an unsampled core is written as nan on purpose; nothing else may be
    case "$csv" in */profile.csv|*/summary.csv|*/gradation.csv) ;; *) fail "$csv holds a non-finite value" ;; esac
  fi
done
if command -v gnuplot >/dev/null; then
  for png in postProcessing/generateGradation/gradation.png postProcessing/packBed/profile.png; do
    [ -s "$png" ] || fail "$png missing"
  done
fi
if [ -f postProcessing/packBed/summary.csv ]; then
  size=$(awk -F, 'NR==2 {print $8}' postProcessing/packBed/summary.csv)
  # the surface of every bin with particles within one mean particle size of the section's surface
  awk -F, -v d="$size" 'NR>1 && $2!="nan" { diff=$4; if (diff<0) diff=-diff; if (diff>d) bad++ }
       END { exit bad>0 }' postProcessing/packBed/profile.csv || fail "bed surface further than $size m from the section"
  awk -F, 'END { exit !($6 == 1) }' postProcessing/packBed/phases.csv || fail "the relaxation did not reach the ratio criterion"
fi
[ "$failures" = 0 ] && echo "tutorial $name: all checks passed"
exit "$failures"

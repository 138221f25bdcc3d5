#!/usr/bin/env bash
# runTutorial.sh SOURCE_DIR BIN_DIR WORK_DIR CASE: run tutorials/CASE/Allrun -test and check what it
# wrote: every stage opens with the VTK readers and loads into the engine, CSV tables are finite, the
# packed bed follows the section within one mean particle size and reached equilibrium, the sleeper
# clump has the solid's mass and inertia and no ballast overlaps it, and the voids are empty with no
# base contact over them; the load tests wrote their stages, snapshot series and plots. The tutorials run in WORK_DIR/tutorials: `normal` copies them there afresh;
# the hanging cases then branch from its placeSleeper stage, as they do in the source tree.
set -uo pipefail
src="$1" bin="$2" work="$3" name="$4"
if [ "$name" = normal ]; then
  rm -rf "$work"
  mkdir -p "$work"
  cp -r "$src/tutorials" "$work/tutorials"
  # only what is under version control runs: the outputs of earlier runs in the source tree go
  for c in "$work"/tutorials/*/; do
    if [ -x "$c/Allclean" ]; then BDEM_DIR="$src" "$c/Allclean" || { echo "FAIL: $c/Allclean"; exit 1; }; fi
  done
elif [ ! -d "$work/tutorials/normal/stages/placeSleeper" ]; then
  echo "FAIL: $work/tutorials/normal has no placeSleeper stage (the tutorial.normal test runs first)"
  exit 1
else
  # a case run before (the Release pass, when the sanitizer pass runs it again) would be kept as it is
  BDEM_DIR="$src" "$work/tutorials/$name/Allclean" || { echo "FAIL: $name/Allclean"; exit 1; }
fi
. "$src/tests/support/finiteCsv.sh"
cd "$work/tutorials/$name" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# iniValue FILE SECTION KEY: the value of KEY under [SECTION] of an INI-style file (a preset, materials)
iniValue() {
  awk -F= -v want="[$2]" -v key="$3" '/^\[/ {section=$0}
    section == want { k = $1; gsub(/ /, "", k); if (k == key) { v = $2; gsub(/ /, "", v); print v } }' "$1"
}
startMarker=$(mktemp)
trap 'rm -f "$startMarker"' EXIT

# Under the sanitizers (Alltest's second pass, which runs middleHanging again) runCyclic runs the loaded
# cycles alone: the creep baseline is the same code without the load, which apps.loadTests runs there,
# and it doubled this case's runCyclic (the case took 190 s against 96 s the run before, on a slower day)
if [ "${BDEM_UNDER_SANITIZERS:-0}" = 1 ] && ! grep -q '^\[creep\]' system/runCyclicDict; then printf '\n[creep]\nbaseline = none\n' >> system/runCyclicDict; fi
BDEM_DIR="$src" BDEM_BIN="$bin" ./Allrun -test || { echo "FAIL: Allrun -test exited $?"; exit 1; }
expected=(voidSleeper runCyclic pushLateral analyseBreakage)
[ "$name" = normal ] && expected=(generateGradation packBed placeSleeper "${expected[@]}")
for tool in "${expected[@]}"; do
  [ -f "stages/$tool/stageInfo" ] || fail "stages/$tool was not written"
  [ -f "log.$tool" ] || fail "log.$tool missing"
  [ "stages/$tool/stageInfo" -nt "$startMarker" ] || fail "stages/$tool was not written by this run"
done
for log in log.*; do tail -1 "$log" | grep -x End >/dev/null || fail "$log does not end with End"; done
for stage in stages/*/ stages/runCyclic/snapshots/*/; do
  [ -f "$stage/state.vtm" ] || continue # analyseBreakage writes a point layer, not a state
  "$bin/checkStage" "$stage" --min-spheres 1 > /dev/null || fail "stage $stage does not read back"
done
# The test preset sets a controlDict key; the stage of every simulating tool must have run with it,
# or a preset's controlDict values have stopped reaching the tools
presetLimit=$(iniValue "$src/etc/presets/test" controlDict run.stepLimit)
for tool in packBed placeSleeper voidSleeper runCyclic pushLateral; do
  [ -f "stages/$tool/state.vtm" ] && ! grep -q '^branchedFrom' "stages/$tool/stageInfo" || continue
  limit=$("$bin/checkStage" "stages/$tool" --print-scene | awk '{ for (i = 1; i < NF; ++i) if ($i == "stepLimit") print $(i + 1) }')
  [ "$limit" = "${presetLimit:-bound}" ] || fail "stages/$tool ran at step limit '$limit', the test preset sets '${presetLimit:-bound}'"
done
if [ -f stages/runCyclic/snapshots.pvd ]; then
  for f in $(grep -o 'file="[^"]*"' stages/runCyclic/snapshots.pvd | cut -d'"' -f2); do
    [ -f "stages/runCyclic/$f" ] || fail "snapshots.pvd names $f, which does not exist"
  done
  [ "$(grep -c '<DataSet' stages/runCyclic/snapshots.pvd)" -ge 2 ] || fail "snapshots.pvd lists fewer than two snapshots"
else
  fail "stages/runCyclic/snapshots.pvd missing"
fi
[ -s stages/analyseBreakage/breaks.vtp ] || fail "stages/analyseBreakage/breaks.vtp missing"
for csv in $(find postProcessing -name '*.csv'); do
  head -1 "$csv" | grep '\[' >/dev/null || fail "$csv header has no units"
  csvHasNonFinite "$csv" && fail "$csv holds a non-finite value"
done
if command -v gnuplot >/dev/null; then
  for png in generateGradation/gradation.png packBed/profile.png placeSleeper/baseSupport.png voidSleeper/baseSupport.png \
             runCyclic/settlement.png runCyclic/contactForce.png runCyclic/brokenBonds.png runCyclic/monitors.png \
             pushLateral/resistance.png analyseBreakage/brokenTotal.png; do
    [ -d "postProcessing/${png%%/*}" ] || continue
    [ -s "postProcessing/$png" ] || fail "postProcessing/$png missing"
  done
fi
if [ -f postProcessing/packBed/summary.csv ]; then
  size=$(awk -F, 'NR==2 {print $8}' postProcessing/packBed/summary.csv)
  # the surface of every bin with particles within one mean particle size of the section's surface
  awk -F, -v d="$size" 'NR>1 && $2!="nan" { diff=$4; if (diff<0) diff=-diff; if (diff>d) bad++ }
       END { exit bad>0 }' postProcessing/packBed/profile.csv || fail "bed surface further than $size m from the section"
  awk -F, 'END { exit !($6 == 1) }' postProcessing/packBed/phases.csv || fail "the relaxation did not reach the ratio criterion"
fi
density=$(iniValue constant/materials sleeper density)
if [ -f stages/placeSleeper/stageInfo ] && ! grep -q '^branchedFrom' stages/placeSleeper/stageInfo; then
  # the sleeper's rest criterion as the tool took it (its log's effective settings, the preset's included)
  restSpeed=$(awk '$1 == "relax.sleeperSpeed" && $2 == "=" { print $3; exit }' log.placeSleeper)
  [ -n "$restSpeed" ] || fail "log.placeSleeper gives no relax.sleeperSpeed"
  "$bin/checkSleeper" placed stages/placeSleeper "${density:-2800}" "$restSpeed" || fail "the placed sleeper"
fi
if [ -d stages/voidSleeper ]; then
  "$bin/checkSleeper" voided stages/voidSleeper || fail "the voids under the sleeper"
  [ -s stages/voidSleeper/sleeper.vtp ] || fail "stages/voidSleeper/sleeper.vtp missing"
fi
[ "$failures" = 0 ] && echo "tutorial $name: all checks passed"
exit "$failures"

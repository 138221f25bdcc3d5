#!/usr/bin/env bash
# mirrorHalf.sh BIN_DIR: the tools on a half model (section.symmetry = centreline). packBed packs the half
# x >= 0 with a mirror plane at x = 0 (no left wall or slope, spheres meeting their images, nothing below
# the plane); placeSleeper cuts the sleeper there (one clump the plane cuts, no sphere on the plane);
# runCyclic loads the half; pushLateral, whose push breaks the symmetry, pushes the whole scene rebuilt
# from the half: no plane, twice the spheres, the bed on both sides. A misspelt symmetry and a void pattern
# that is not symmetric about the plane are refused by name.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"

half=(-set run.preset=test)
# the tools that read constant/bedSection take it; the later ones run with the plane their input stage has
sym=(-set section.symmetry=centreline)
c="$work/case"
mkdir -p "$c/system" "$c/constant"
for f in system/generateGradationDict system/packBedDict system/placeSleeperDict system/runCyclicDict \
         system/pushLateralDict constant/materials constant/bedSection constant/sleeper; do : > "$c/$f"; done
toolOptions=("${half[@]}") model="the half model"
. "$here/../support/caseChain.sh"

runOnCase generateGradation "${sym[@]}" -set curve.file=specialGradeMidline
# loose targets and no plate: this checks the half model, not the packing
runOnCase packBed "${sym[@]}" -set compaction.control=none -set rain.ratio=0.3 -set relax.ratio=0.3
[ "$(scene mirrorPlanes packBed)" = 1 ] || fail "packBed: the state has no mirror plane at x = 0"
awk -v x="$(scene minX packBed)" 'BEGIN { exit !(x >= 0) }' || fail "packBed: a sphere at x = $(scene minX packBed) < 0"
[ "$(scene mirrorContacts packBed)" -gt 0 ] || fail "packBed: no sphere touches its mirror image"
# floor, two ends and the right slope; the whole section has the left slope too
[ "$(scene walls packBed)" = 4 ] || fail "packBed: $(scene walls packBed) walls in the half model, expected 4"

runOnCase placeSleeper "${sym[@]}" -set fill.ratio=0.3 -set relax.ratio=0.3 -set run.kineticDecay=0.3
[ "$(scene cutClumps placeSleeper)" = 1 ] || fail "placeSleeper: $(scene cutClumps placeSleeper) clumps cut by the plane, expected the sleeper"
awk -v x="$(scene minX placeSleeper)" 'BEGIN { exit !(x > 0) }' || fail "placeSleeper: a sphere at x = $(scene minX placeSleeper), on or below the plane"

# a void pattern the half model cannot stand for is refused, naming the key: a box beyond the plane (it
# would remove nothing) and one across it unevenly (its mirror image would be another void)
: > "$c/system/voidSleeperDict"
before=$(ls "$c/stages")
for box in "-0.05 -0.02 -0.01 0.01 -0.03 0" "-0.03 0.01 -0.01 0.01 -0.03 0"; do
  expect 1 "void.boxes.*box1" -- "$bin/voidSleeper" -case "$c" "${half[@]}" -set void.case=custom -set "void.boxes=$box"
done
[ "$(ls "$c/stages")" = "$before" ] || fail "a refused void pattern wrote a stage"

# the loaded half alone (the creep baseline runs the same code unloaded; apps.loadTests checks it)
runOnCase runCyclic -from placeSleeper -set load.cycles=1 -set creep.baseline=none
[ -f "$c/postProcessing/runCyclic/summary.csv" ] || fail "runCyclic wrote no summary"
runOnCase pushLateral -from runCyclic -set push.displacement=0.0004 -set report.displacement=0.0002 -set report.window=0.0002
[ "$(scene mirrorPlanes pushLateral)" = 0 ] || fail "pushLateral: its stage is still mirrored"
awk -v x="$(scene minX pushLateral)" 'BEGIN { exit !(x < 0) }' || fail "pushLateral: no bed at x < 0 in the whole scene"
[ "$(spheres pushLateral)" = "$((2 * $(spheres runCyclic)))" ] ||
  fail "pushLateral: $(spheres pushLateral) spheres, not twice the half model's $(spheres runCyclic)"
[ -f "$c/postProcessing/pushLateral/summary.csv" ] || fail "pushLateral wrote no summary"

expect 1 "section.symmetry" -- "$bin/packBed" -case "$c" -set run.preset=test -set section.symmetry=center -overwrite

[ "$failures" = 0 ] && echo "half model: packed, sleeper cut, loaded, and pushed as the whole scene rebuilt from it"
exit "$((failures > 0))"

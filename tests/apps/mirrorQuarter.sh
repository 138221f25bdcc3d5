#!/usr/bin/env bash
# mirrorQuarter.sh BIN_DIR: the tools on a quarter model of a periodic bay (section.symmetry = centreline,
# section.ends = mirror): packBed packs the quarter x >= 0, y in [L/2, L] between mirror planes at the
# centreline, the sleeper's mid-plane and mid-crib (no end walls); placeSleeper cuts the sleeper at two of
# them (a quarter of its mass and inertia, no sphere on either plane); runCyclic loads the quarter with
# half of each fastener of its rail seat, which lie on the mid-plane; pushLateral unfolds the centreline
# only and pushes the half bay (twice the spheres, the mirror ends kept, the sleeper still cut at its
# mid-plane, its resistance the whole sleeper's); with push.ends = unfold it pushes the whole scene (four
# times the spheres, periodic along the track with period L) and the resistance agrees with the half
# bay's. A void that is not symmetric about the sleeper's mid-plane and a bay too short for mirror ends
# are refused by name.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"

preset=(-set run.preset=test)
length=0.15 # the test preset's 0.1 m is shorter than the two particle sizes a bay between mirror ends needs
c="$work/case"
mkdir -p "$c/system" "$c/constant"
for f in system/generateGradationDict system/packBedDict system/placeSleeperDict system/runCyclicDict \
         system/pushLateralDict system/analyseBreakageDict constant/materials constant/sleeper; do : > "$c/$f"; done
printf '[section]\nsymmetry = centreline\nends = mirror\nmodelLength = %s\n' "$length" > "$c/constant/bedSection"
toolOptions=("${preset[@]}") model="the quarter model"
. "$here/../support/caseChain.sh"
# within LOW HIGH VALUE: LOW <= VALUE <= HIGH
within() { awk -v lo="$1" -v hi="$2" -v x="$3" 'BEGIN { exit !(x >= lo && x <= hi) }'; }

runOnCase generateGradation -set curve.file=specialGradeMidline
expect 1 "section.modelLength.*mirror" -- "$bin/packBed" -case "$c" "${preset[@]}" -set section.modelLength=0.02 \
  -set profile.baseWidth=0.015 -set profile.topWidth=0.01 # a sleeper that fits, so the mirror check speaks
# loose targets and no plate: this checks the quarter model, not the packing
runOnCase packBed -set compaction.control=none -set rain.ratio=0.3 -set relax.ratio=0.3
# bits: x lower (1), y lower (2), y upper (16)
[ "$(scene mirrorPlanes packBed)" = 19 ] || fail "packBed: mirror planes $(scene mirrorPlanes packBed), expected 19 (x = 0, y = L/2, y = L)"
within 0 1 "$(scene minX packBed)" || fail "packBed: a sphere at x = $(scene minX packBed) < 0"
within 0.075 "$length" "$(scene minY packBed)" || fail "packBed: a sphere at y = $(scene minY packBed), before the mid-plane"
within 0.075 "$length" "$(scene maxY packBed)" || fail "packBed: a sphere at y = $(scene maxY packBed), beyond mid-crib"
[ "$(scene mirrorContacts packBed)" -gt 0 ] || fail "packBed: no sphere touches a mirror image"
# the floor and the right slope: no end walls, no left slope
[ "$(scene walls packBed)" = 2 ] || fail "packBed: $(scene walls packBed) walls in the quarter model, expected 2"

runOnCase placeSleeper -set fill.ratio=0.3 -set relax.ratio=0.3 -set run.kineticDecay=0.3
[ "$(scene cutClumps placeSleeper)" = 1 ] || fail "placeSleeper: $(scene cutClumps placeSleeper) clumps cut by the planes, expected the sleeper"
"$bin/checkSleeper" placed "$c/stages/placeSleeper" 2800 > "$c/checkSleeper.out" || { cat "$c/checkSleeper.out"; fail "placeSleeper: the sleeper part"; }
grep -q "cut by 2 mirror planes" "$c/checkSleeper.out" || fail "placeSleeper: the sleeper is not cut by the centreline and the mid-plane"

# a custom void must be symmetric about the sleeper's mid-plane (y = L/2) as well as the centreline
: > "$c/system/voidSleeperDict"
before=$(ls "$c/stages")
expect 1 "void.boxes.*box1.*mid-plane" -- "$bin/voidSleeper" -case "$c" "${preset[@]}" -set void.case=custom \
  -set "void.boxes=-0.02 0.02 -0.005 0.015 -0.03 0"
[ "$(ls "$c/stages")" = "$before" ] || fail "a refused void pattern wrote a stage"

runOnCase runCyclic -from placeSleeper -set load.cycles=1 -set creep.baseline=none
# the rail seat's two fasteners lie on the mid-plane: the quarter carries half of each
awk -F, 'NR > 1 && $3 != 0 { r = $4 / $3; if (r < 0.999999 || r > 1.000001) bad = 1; n++ } END { exit bad || n == 0 }' \
  "$c/postProcessing/runCyclic/samples.csv" || fail "runCyclic: the quarter's total load is not one fastener's load"

push=(-from runCyclic -set push.displacement=0.0004 -set report.displacement=0.0002 -set report.window=0.0002)
# the resistance at the report point (summary.csv, column 2)
resistance() { awk -F, 'NR == 2 { print $2 }' "$c/postProcessing/pushLateral/summary.csv"; }
runOnCase pushLateral "${push[@]}" -set push.ends=unfold
[ "$(scene mirrorPlanes pushLateral)" = 0 ] || fail "pushLateral (ends unfolded): its stage is still mirrored"
[ "$(scene periodicAxis pushLateral)" = 1 ] || fail "pushLateral: the whole scene is not periodic along the track"
within 0.149999 0.150001 "$(scene period pushLateral)" || fail "pushLateral: period $(scene period pushLateral), expected $length"
within -1 0.075 "$(scene minY pushLateral)" || fail "pushLateral: no bed before the sleeper's mid-plane in the whole scene"
[ "$(spheres pushLateral)" = "$((4 * $(spheres runCyclic)))" ] ||
  fail "pushLateral: $(spheres pushLateral) spheres, not four times the quarter model's $(spheres runCyclic)"
wholeBay=$(resistance)

runOnCase pushLateral "${push[@]}" -overwrite
[ "$(scene mirrorPlanes pushLateral)" = 18 ] || fail "pushLateral: mirror planes $(scene mirrorPlanes pushLateral), expected 18 (y = L/2, y = L)"
[ "$(scene cutClumps pushLateral)" = 1 ] || fail "pushLateral: the sleeper is not cut at its mid-plane in the half bay"
within -1 0 "$(scene minX pushLateral)" || fail "pushLateral: no bed left of the centreline in the half bay"
[ "$(spheres pushLateral)" = "$((2 * $(spheres runCyclic)))" ] ||
  fail "pushLateral: $(spheres pushLateral) spheres, not twice the quarter model's $(spheres runCyclic)"
halfBay=$(resistance)
# the same bed and push: the two differ by how their rounding grows over the push, not by a factor of 2
awk -v h="$halfBay" -v w="$wholeBay" 'BEGIN { exit !(h > 0 && w > 0 && h / w > 0.8 && h / w < 1.25) }' ||
  fail "pushLateral: resistance of the half bay $halfBay N against $wholeBay N for the whole bay"
echo "resistance at 0.2 mm: half bay $halfBay N, whole bay $wholeBay N"
[ -f "$c/postProcessing/pushLateral/summary.csv" ] || fail "pushLateral wrote no summary"
runOnCase analyseBreakage

expect 1 "section.ends" -- "$bin/packBed" -case "$c" "${preset[@]}" -set section.ends=mirrored -overwrite

[ "$failures" = 0 ] && echo "quarter model: packed, sleeper cut twice, loaded by half fasteners, pushed as the half bay and as the whole periodic bay"
exit "$((failures > 0))"

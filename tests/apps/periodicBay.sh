#!/usr/bin/env bash
# periodicBay.sh BIN_DIR: the tools on a bed with periodic ends (section.ends = periodic) and the spectral
# step (run.stepLimit = spectral). packBed makes a bay that repeats along the track: no end walls, touching
# pairs across the boundary, the state saved with the step limit; placeSleeper, with its own step limit
# over the bed's, fills the cribs of that bay without overlaps across the boundary; a period shorter than two particle sizes is
# refused naming the key, and leaves the stage that is there untouched. packBed and placeSleeper, held to
# a ratio out of reach, end their relaxations at rest by creep (relax.creepSpeed), and say so
# (placeSleeper on the bed's criteria alone: at a creep of 1 cm/s the sleeper does not come to rest).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"

small=(-set section.topWidth=0.2 -set section.thickness=0.06 -set section.cribHeight=0.04
       -set section.shoulderHeap=0.02 -set section.shoulderStart=0.05 -set section.modelLength=0.14
       -set section.ends=periodic -set run.stepLimit=spectral)
c="$work/case"
mkdir -p "$c/system" "$c/constant"
touch "$c/system/generateGradationDict" "$c/system/packBedDict" "$c/constant/materials" "$c/constant/bedSection"
"$bin/generateGradation" -case "$c" "${small[@]}" -set curve.file=specialGradeMidline -set clusters.maxSpheres=8 \
  >/dev/null || { echo "FAIL: generateGradation"; exit 1; }
# loose targets and no plate: this checks the periodic bay, not the packing (the engine's tests check
# that wrapping bodies give the same bytes for any thread count). The ratio is out of reach, so the
# settling, unloading and relaxation end at rest by creep (short windows, a loose cap)
"$bin/packBed" -case "$c" "${small[@]}" -threads "${BDEM_TEST_THREADS:-2}" -set compaction.control=none -set rain.ratio=0.3 \
  -set relax.ratio=1e-9 -set relax.creepSpeed=0.01 -set relax.creepWindow=0.005 -set relax.creepRatio=0.3 \
  >"$c/log" 2>&1 || { tail "$c/log"; echo "FAIL: packBed with periodic ends"; exit 1; }
grep "finished in" "$c/log"
grep -q "^atRestBy = creep" "$c/stages/packBed/stageInfo" || fail "packBed: stageInfo does not say the bed is at rest by creep"
for phase in settle unload relax; do
  grep -q "^$phase: at rest by creep (mass centre sinking .* below 0.01 m/s over 2 windows of 0.005 s" "$c/log" ||
    fail "packBed: the $phase phase did not end at rest by creep"
done
# phases.csv: converged (column 6) and at rest by creep (8) in the last three phases, the creep speed (7)
# below the limit
tail -n 3 "$c/stages/packBed/postProcessing/phases.csv" |
  awk -F, '!($6 == 1 && $8 == 1 && $7 < 0.01 && $7 > -0.01) { bad = 1 } END { exit bad }' ||
  fail "packBed: phases.csv does not record the phases at rest by creep: $(tail -n 3 "$c/stages/packBed/postProcessing/phases.csv")"
scene=$("$bin/checkStage" "$c/stages/packBed" --print-scene) || fail "the periodic bed does not load: $scene"
read -r _ axis _ period _ limit _ walls _ crossing _ <<<"$scene"
[ "$axis" = 1 ] && [ "$period" = 0.14 ] || fail "packBed: periodic axis $axis, period $period; expected y (1), 0.14 m"
[ "$limit" = spectral ] || fail "packBed: the state runs with the $limit step limit, not run.stepLimit's spectral"
# the floor and the two slope walls; end walls would make it 5
[ "$walls" -le 3 ] || fail "packBed: $walls walls with periodic ends"
[ "$crossing" -gt 0 ] || fail "packBed: no touching pair across the periodic boundary"

# the cribs of a periodic bay: the sleeper of the test preset
cat > "$c/constant/sleeper" <<'EOF'
[profile]
length = 0.1
railSeatHeight = 0.05
centreHeight = 0.04
baseWidth = 0.04
topWidth = 0.03
railSeat = 0.03
centreLength = 0.02
fastenerOffset = 0.01
EOF
: > "$c/system/placeSleeperDict"
# run.stepLimit = bound here, after packBed's spectral: the tool's own choice goes over its input stage's
"$bin/placeSleeper" -case "$c" "${small[@]}" -set run.stepLimit=bound -threads "${BDEM_TEST_THREADS:-2}" -set sleeper.sphereRadius=0.004 \
  -set fill.ratio=0.3 -set relax.ratio=1e-9 -set relax.creepSpeed=0.01 -set relax.creepWindow=0.005 -set relax.creepRatio=0.3 \
  -set run.kineticDecay=0.3 -set relax.sleeperSpeed=0 >"$c/log.place" 2>&1 || { tail "$c/log.place"; fail "placeSleeper on the periodic bed"; }
grep "finished in" "$c/log.place"
# its relaxation (rigid particles, then the bonds) comes to rest by creep as packBed's does
for phase in relax bonds; do
  grep -q "^$phase: at rest by creep" "$c/log.place" || fail "placeSleeper: the $phase phase did not end at rest by creep"
done
if [ -d "$c/stages/placeSleeper" ]; then
  scene=$("$bin/checkStage" "$c/stages/placeSleeper" --print-scene) || fail "the placed sleeper does not load: $scene"
  read -r _ axis _ _ _ limit _ _ _ crossing _ <<<"$scene"
  [ "$axis" = 1 ] || fail "placeSleeper lost the bed's periodic axis: $scene"
  [ "$limit" = bound ] || fail "placeSleeper ran with the $limit step limit of its input, not its own run.stepLimit = bound"
  [ "$crossing" -gt 0 ] || fail "placeSleeper: no touching pair across the periodic boundary"
fi

# a period too short for the particles: the key, the value and the allowed range; the stage stays as it was
before=$(md5sum "$c/stages/packBed/spheres.vtp")
expect 1 "constant/bedSection: 'section.modelLength' = 0.1 is not allowed; allowed range: more than two particle sizes" -- \
  "$bin/packBed" -case "$c" "${small[@]}" -set section.modelLength=0.1 -overwrite
[ "$(md5sum "$c/stages/packBed/spheres.vtp")" = "$before" ] || fail "the refused packBed changed the stage"

[ "$failures" = 0 ] && echo "periodic bay: no end walls, pairs across the boundary, cribs filled, a short period refused"
exit "$((failures > 0))"

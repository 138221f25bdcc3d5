#!/usr/bin/env bash
# Bad input to placeSleeper and voidSleeper, on a copy of the normal tutorial after its -test run (the
# tutorialBed fixture): each is refused with exit 1 and a message naming the key or region and why, and
# the existing stages stay as they were.
# Usage: sleeperInput.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/voidSleeper" ] || { echo "FAIL: $source has no voidSleeper stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$source" "$work/case"
cd "$work/case" || exit 1
test=(-set run.preset=test)
. "$here/../support/expect.sh"
before=$(cat stages/*/stageInfo | md5sum)
void=("$bin/voidSleeper" -case . -overwrite "${test[@]}")
expect 1 "void.case.*endsHanging" -- "${void[@]}" -set void.case=middle
expect 1 "void.depth.*(0, inf)" -- "${void[@]}" -set void.depth=-0.02
expect 1 "does not lie under the sleeper.*ends" -- "${void[@]}" -set void.case=custom -set "void.boxes=0.06 0.09 -0.01 0.01 -0.02 0"
expect 1 "below the formation" -- "${void[@]}" -set void.case=custom -set "void.boxes=-0.02 0.02 -0.01 0.01 -0.5 0"
expect 1 "not below the sleeper base" -- "${void[@]}" -set void.case=custom -set "void.boxes=-0.02 0.02 -0.01 0.01 0.01 0.02"
expect 1 "is not a box" -- "${void[@]}" -set void.case=custom -set "void.boxes=-0.02 0.02 -0.01"
expect 1 "unsupported\|does not lie under" -- "${void[@]}" -set void.case=endsHanging -set void.unsupportedLength=0.5
cat > open.off <<'MESH'
OFF
4 3 0
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
MESH
place=("$bin/placeSleeper" -case . -overwrite "${test[@]}")
expect 1 "open.off.*not closed" -- "${place[@]}" -set sleeper.shape=mesh -set sleeper.mesh=open.off
expect 1 "mesh file does not exist" -- "${place[@]}" -set sleeper.shape=mesh -set sleeper.mesh=none.stl
expect 1 "centreLength" -- "${place[@]}" -set profile.centreLength=0.08
expect 1 "sleeper.sphereRadius.*no sphere fits" -- "${place[@]}" -set sleeper.sphereRadius=0.05
expect 1 "more than the model length" -- "${place[@]}" -set profile.baseWidth=0.2 -set profile.topWidth=0.1
# a sleeper that does not come to rest within the relaxation's time fails it, naming the key
expect 2 "sleeper still moves.*relax.sleeperSpeed" -- "${place[@]}" -set relax.sleeperSpeed=1e-9 -set relax.maxTime=0.02
[ "$(cat stages/*/stageInfo | md5sum)" = "$before" ] || fail "a refused run changed a stage"
# Every shipped preset's sleeper fits its bay, and a bay that cannot hold its sleeper is refused before
# the bed is read. In a case whose packBed stage is only a stub stageInfo, placeSleeper with a preset that
# fits gets past the check and stops where it reads the stub. The engineering preset's bay was once
# 0.3 m, narrower than its 0.32 m sleeper, which showed only after 77 minutes of packing.
mkdir -p "$work/stub/system" "$work/stub/constant" "$work/stub/stages/packBed"
touch "$work/stub/system/placeSleeperDict" "$work/stub/constant/"{sleeper,materials,bedSection} "$work/stub/stages/packBed/stageInfo"
for preset in $(ls "$here/../../etc/presets"); do
  expect 1 "packBed/stageInfo' has no stageInfoChecksum" -- "$bin/placeSleeper" -case "$work/stub" -set run.preset="$preset"
done
expect 1 "0.32 m wide, more than the model length 0.3 m.*section.modelLength" -- \
  "$bin/placeSleeper" -case "$work/stub" -set run.preset=engineering -set section.modelLength=0.3
[ ! -e "$work/stub/stages/placeSleeper" ] || fail "a refused placeSleeper wrote its stage"
# packBed makes the same check, before the packing that would otherwise come first
pack="$work/packStub"
mkdir -p "$pack/system" "$pack/constant" "$pack/stages/generateGradation"
touch "$pack/system/packBedDict" "$pack/constant/"{sleeper,materials,bedSection} "$pack/stages/generateGradation/stageInfo"
expect 1 "generateGradation/stageInfo' has no stageInfoChecksum" -- "$bin/packBed" -case "$pack" -set run.preset=engineering
expect 1 "0.32 m wide, more than the model length 0.3 m.*section.modelLength" -- \
  "$bin/packBed" -case "$pack" -set run.preset=engineering -set section.modelLength=0.3
expect 1 "reaches beyond the bed top" -- "$bin/packBed" -case "$pack" -set run.preset=engineering -set section.topWidth=1.8 -set section.shoulderStart=0.6
[ "$(ls -A "$pack/stages")" = generateGradation ] || fail "a refused packBed wrote into the stages"
# a bed with no sleeper (no constant/sleeper) needs none, and a sleeper key for it is refused
rm "$pack/constant/sleeper"
expect 1 "generateGradation/stageInfo' has no stageInfoChecksum" -- \
  "$bin/packBed" -case "$pack" -set run.preset=engineering -set section.modelLength=0.3
expect 1 "profile.length' is a key of constant/sleeper, which packBed reads only where the case has it" -- \
  "$bin/packBed" -case "$pack" -set profile.length=2
expect 1 "unknown key 'profile.lenght'.*nearest in its dictionaries" -- "$bin/packBed" -case "$pack" -set profile.lenght=2
[ "$failures" = 0 ] && echo "sleeper input: all checks passed"
exit "$failures"

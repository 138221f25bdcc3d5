#!/usr/bin/env bash
# What every tool must do with bad input, missing stages, overwrites, kills, -help and -printDict.
# Usage: toolBehaviour.sh BIN_DIR  (runs in a temporary case; exits non-zero on the first failed check)
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"

small=(-set section.topWidth=0.3 -set section.thickness=0.1 -set section.cribHeight=0.05
       -set section.shoulderHeap=0.03 -set section.shoulderStart=0.05 -set section.modelLength=0.12)
case="$work/case"
mkdir -p "$case/system" "$case/constant"
for tool in generateGradation packBed placeSleeper voidSleeper runCyclic pushLateral analyseBreakage; do
  # -help, -version and -printDict work without a case
  expect 0 "Usage: $tool" -- "$bin/$tool" -help
  expect 0 "$tool 0." -- "$bin/$tool" -version
  expect 0 "^seed = 1" -- "$bin/$tool" -printDict
  if "$bin/$tool" -help | grep "constant/bedSection" >/dev/null; then
    expect 0 "section.topWidth\|topWidth = 3.6" -- "$bin/$tool" -printDict constant/bedSection
  fi
  expect 1 "is not a dictionary" -- "$bin/$tool" -printDict system/nothing
  expect 1 "unrecognised option\|unknown option\|unrecognized" -- "$bin/$tool" -case "$case" -bogus
  # a missing dictionary names the file and the way to make one
  expect 1 "system/${tool}Dict: dictionary not found" -- "$bin/$tool" -case "$case"
done
expect 1 "does not exist" -- "$bin/generateGradation" -case "$work/nowhere"

touch "$case/system/generateGradationDict" "$case/system/packBedDict" "$case/constant/materials" "$case/constant/bedSection"
cat > "$case/constant/gradation.csv" <<'CSV'
sieve size [mm],passing [%],lower [%],upper [%]
22.4,1.5,0,3
31.5,13,1,25
40,47.5,30,65
50,84.5,70,99
63,100,100,100
CSV
gg=("$bin/generateGradation" -case "$case" "${small[@]}" -set clusters.maxSpheres=10)

# a typo in a dictionary: the message names the file, the key and the nearest valid one
printf '[clusters]\nminSphere = 8\n' > "$case/system/generateGradationDict"
expect 1 "did you mean 'clusters.minSpheres'" -- "${gg[@]}"
printf '[clusters]\nminSpheres = 2\n' > "$case/system/generateGradationDict"
expect 1 "clusters.minSpheres' = 2 is not allowed; allowed range: \[4, 1000\]" -- "${gg[@]}"
printf '[amount]\nporosity = 0.4.1\n' > "$case/system/generateGradationDict"
expect 1 "'0.4.1'" -- "${gg[@]}"
: > "$case/system/generateGradationDict"
printf '[ballast]\nnormalStiffness = -1e8\n' > "$case/constant/materials"
expect 1 "constant/materials: 'ballast.normalStiffness' = -1e8" -- "${gg[@]}"
: > "$case/constant/materials"
expect 1 "unknown key 'clusters.maxSphere'" -- "${gg[@]}" -set clusters.maxSphere=3
# the suggestion comes from whichever of the tool's dictionaries holds the nearest key
expect 1 "nearest in its dictionaries: 'section.topWidth'" -- "$bin/packBed" -case "$case" -set section.topWdith=1
# a geometry key far out of range is refused by its range, before any arithmetic could overflow
expect 1 "'section.topWidth' = 1e+*308 is not allowed; allowed range: (0, 100)" -- "$bin/packBed" -case "$case" -set section.topWidth=1e308
printf 'sieve size [mm],passing [%%]\n22.4,50\n31.5,40\n63,100\n' > "$case/constant/bad.csv"
expect 1 "'curve.file' = 'constant/bad.csv': .*cannot decrease" -- "${gg[@]}" -set curve.file=constant/bad.csv
expect 1 "'curve.file' = 'constant/none.csv': no such file" -- "${gg[@]}" -set curve.file=constant/none.csv
# sizes that each pass their range but not together: said as such, naming the keys
expect 1 "shoulder heap cannot fit: with section.slope = 99" -- "${gg[@]}" -set section.slope=99 -set section.shoulderHeap=0.03

# presets: an unknown name lists the presets; a case's own preset with a typo names the preset, the
# dictionary and the nearest key; a good one applies under the case's file and is recorded in the log
expect 1 "-set run.preset = 'tset'.*preset 'tset'.*no such file.*quick" -- "${gg[@]}" -set run.preset=tset
printf '[run]\npreset = true\n' > "$case/system/controlDict"
expect 1 "system/controlDict: 'run.preset' = 'true'" -- "${gg[@]}"
rm "$case/system/controlDict"
printf '[generateGradationDict]\nclusters.maxSphere = 9\n' > "$case/myPreset"
expect 1 "preset './myPreset'.*\[generateGradationDict\]: unknown key 'clusters.maxSphere'; did you mean 'clusters.maxSpheres'" -- \
  "${gg[@]}" -set run.preset=./myPreset
printf '[generateGradationDict]\nclusters.minSpheres = 9\n[bedSection]\nsection.slope = 2\n' > "$case/myPreset"
expect 0 "section.slope = 2   # from the preset" -- "${gg[@]}" -set run.preset=./myPreset -overwrite
grep -q "^preset = ./myPreset" "$case/stages/generateGradation/stageInfo" || fail "stageInfo does not record the preset"
rm -rf "$case/stages" "$case/postProcessing" "$case/myPreset"

# the input stage of packBed is missing
expect 1 "input stage 'generateGradation' is missing" -- "$bin/packBed" -case "$case" "${small[@]}"

# a good run, then a refused overwrite that leaves the stage as it was
expect 0 "^End" -- "${gg[@]}"
[ -f "$case/stages/generateGradation/stageInfo" ] || fail "no stage after a good run"
before=$(cd "$case/stages/generateGradation" && find . -type f | sort | xargs cat | md5sum)
expect 3 "refused to overwrite" -- "${gg[@]}"
after=$(cd "$case/stages/generateGradation" && find . -type f | sort | xargs cat | md5sum)
[ "$before" = "$after" ] || fail "a refused overwrite changed the stage"
grep -q "^tool = generateGradation" "$case/stages/generateGradation/stageInfo" || fail "stageInfo lacks the tool"
grep -q "^commandLine = " "$case/stages/generateGradation/stageInfo" || fail "stageInfo lacks the command line"
head -1 "$case/postProcessing/generateGradation/gradation.csv" | grep "sieve size \[m\]" >/dev/null || fail "CSV header lacks units"

# a run killed midway leaves no stage, and the next run is not disturbed by what it left
"$bin/packBed" -case "$case" "${small[@]}" >/dev/null 2>&1 &
pid=$!
sleep 3
# while it runs, the case is its own: a second writer is refused, naming the holder
expect 1 "being written by packBed (pid $pid" -- "${gg[@]}" -overwrite
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
[ ! -e "$case/stages/packBed" ] || fail "a killed packBed left stages/packBed"
# the next tool to start (any tool) clears what the killed run left, and says so
if [ -d "$case/stages/.packBed.partial-$pid" ]; then
  expect 0 "stage packBed: removed what an unfinished run left (.packBed.partial-$pid)" -- "${gg[@]}" -overwrite
  [ ! -e "$case/stages/.packBed.partial-$pid" ] || fail "the killed run's partial folder was not cleared"
else
  fail "packBed killed after 3 s left no partial folder (killed before it began writing?)"
fi

[ "$failures" = 0 ] && echo "all tool behaviour checks passed"
exit "$failures"

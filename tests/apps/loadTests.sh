#!/usr/bin/env bash
# runCyclic, pushLateral and analyseBreakage on a copy of the normal tutorial after its -test run (the
# tutorialBed fixture):
#   - bad input (negative frequency, zero cycles, a monitor outside the bed, a load table out of order,
#     a report point beyond the push) is refused with exit 1 naming the key or row; no stage changes;
#   - a run killed with SIGKILL at a random moment and resumed (also over the half-written folders a kill
#     during a checkpoint or snapshot write leaves) ends bit-identical to an uninterrupted run;
#   - the creep baseline (the same cycles without the load) settles as a run with a table of zero load does,
#     bit for bit, and the net settlement is the loaded one less it;
#   - a breakage zone keeps the particles outside it rigid and writes them back as clusters; a zone with no
#     particle is refused;
#   - the rails hold the sleeper's roll and yaw (sleeper.restraint = rails), free they do not;
#   - the applied load in samples.csv is the formula's; analyseBreakage counts what the engine's
#     per-mode counters say (the quasi-static floor balance is tests/unit/ballast/LoadTestsTest.cpp);
#   - the lateral resistance parts sum to the push force, and halving the rate moves it by less than 20 %;
#   - a push with rigid particles writes the clusters back unchanged, and killed and resumed it ends
#     bit-identical to an uninterrupted push.
# Usage: loadTests.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/voidSleeper" ] || { echo "FAIL: $source has no voidSleeper stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
[ -n "${BDEM_KEEP_WORK:-}" ] && echo "work folder: $work" || trap 'rm -rf "$work"' EXIT
mkdir -p "$work/case/stages"
cp -r "$source/constant" "$source/system" "$work/case/"
for s in generateGradation packBed placeSleeper voidSleeper; do cp -r "$source/stages/$s" "$work/case/stages/"; done
cd "$work/case" || exit 1
test=(-set run.preset=test)
. "$here/../support/expect.sh"

# Under the sanitizers (BDEM_UNDER_SANITIZERS=1, Alltest's second pass) the same checks on a quarter of the
# simulated time (400 Hz) and a push 8 times as fast, without the push at half the rate: the same code for
# less time; the physics checks on them are the Release pass's.
sanitizers=${BDEM_UNDER_SANITIZERS:-0}
frequency=100 pushRate=0.00625
[ "$sanitizers" = 1 ] && frequency=400 pushRate=0.05
# a short run: 3 cycles, a checkpoint and a snapshot after every cycle
cyclic=("$bin/runCyclic" -case . -threads "${BDEM_TEST_THREADS:-2}" "${test[@]}" -set load.frequency=$frequency
        -set load.cycles=3 -set output.samplesPerCycle=10)

before=$(cat stages/*/stageInfo | md5sum)
expect 1 "load.frequency.*(0, 10000)" -- "${cyclic[@]}" -set load.frequency=-20
expect 1 "load.cycles.*\[1, 1e+06\]" -- "${cyclic[@]}" -set load.cycles=0
expect 1 "monitor.points.*inside the bed" -- "${cyclic[@]}" -set "monitor.points=0 0.05 0.5"
expect 1 "monitor.points.*not a point" -- "${cyclic[@]}" -set "monitor.points=0 0.05"
printf 'time [s],force per fastener [N]\n0,0\n0.02,-100\n0.01,-50\n' > constant/load.csv
expect 1 "load.csv: row 4.*increase strictly" -- "${cyclic[@]}" -set load.spectrum=table
rm constant/load.csv
expect 1 "load.csv.*missing" -- "${cyclic[@]}" -set load.spectrum=table
expect 1 "report.displacement" -- "$bin/pushLateral" -case . "${test[@]}" -set report.displacement=0.002
expect 1 "push.rate" -- "$bin/pushLateral" -case . "${test[@]}" -set push.rate=-1
[ "$(cat stages/*/stageInfo | md5sum)" = "$before" ] || fail "a refused run changed a stage"
# an unstable run (a load that drives the sleeper through the bed) stops with the engine's diagnostic
expect 2 "stopped at step" -- "${cyclic[@]}" -set load.amplitude=1e7 -set creep.baseline=none
[ -d stages/runCyclic ] && fail "an unstable run left a stages/runCyclic"

# the uninterrupted reference
"${cyclic[@]}" > log.reference 2>&1 || fail "the reference runCyclic failed: $(tail -5 log.reference)"
mkdir -p reference
cp stages/runCyclic/*.vtp stages/runCyclic/stageInfo postProcessing/runCyclic/samples.csv postProcessing/runCyclic/cycles.csv \
   postProcessing/runCyclic/monitors.csv postProcessing/runCyclic/summary.csv reference/
cp -r stages/runCyclic/snapshots reference/snapshots
rm -rf stages/runCyclic postProcessing/runCyclic

# the creep baseline (on by default) is the same run without the load: its settlement is, bit for bit,
# that of a run whose load is a table of zeros (no load reached another way), and the net settlement in
# the summary is the loaded settlement less it
grep -q "^creep baseline after 3 cycles" log.reference || fail "the reference run has no creep baseline"
# the loaded cycles come first, so a long run shows the load's results and cost before the baseline's
loadedEnd=$(grep -n '^checkpoint after cycle 2:' log.reference | cut -d: -f1)
creepBegin=$(grep -n '^checkpoint after creep cycle 0:' log.reference | cut -d: -f1)
[ -n "$loadedEnd" ] && [ -n "$creepBegin" ] && [ "$loadedEnd" -lt "$creepBegin" ] ||
  fail "the creep baseline did not begin after the loaded run's last checkpoint (lines '$loadedEnd' and '$creepBegin' of log.reference)"
creep=$(sed -n 's/^creepSettlement = //p' reference/stageInfo)
printf 'time [s],force per fastener [N]\n0,0\n1,0\n' > constant/load.csv
"${cyclic[@]}" -set load.spectrum=table -set creep.baseline=none > log.zeroTable 2>&1 || fail "the zero-table run failed: $(tail -5 log.zeroTable)"
zero=$(sed -n 's/^settlement = //p' stages/runCyclic/stageInfo)
echo "settlement without load: $creep m in the creep baseline, $zero m with a table of zeros"
[ -n "$creep" ] && [ "$creep" = "$zero" ] || fail "the creep baseline's settlement ($creep m) is not the zero-load run's ($zero m)"
grep -q "creep baseline" log.zeroTable && fail "creep.baseline = none ran a creep baseline"
awk -F, 'NR == 2 { d = $9 - ($2 - $8); if (d < 0) d = -d; exit !($8 > 0 && d <= 1e-15 * $2) }' reference/summary.csv ||
  fail "summary.csv: the net settlement is not the settlement less the creep: $(tail -1 reference/summary.csv)"
rm -rf stages/runCyclic postProcessing/runCyclic constant/load.csv

# killed at a random moment: before its first checkpoint or after one of them but the last (in the creep
# baseline or in the loaded run), resumed until it finishes
. "$here/../support/killAtCheckpoint.sh"
checkpoints=$(grep -c '^checkpoint after' log.reference)
killAtCheckpoint log.killed '^checkpoint after' 0 $((checkpoints - 1)) "${cyclic[@]}"
[ "$killedStatus" = 137 ] || fail "runCyclic was not killed inside the run (exit $killedStatus)"
# what a kill during a checkpoint or snapshot write leaves behind
if [ -d stages/.runCyclic.work ]; then
  mkdir -p stages/.runCyclic.work/checkpoint_000002.tmp stages/.runCyclic.work/snapshots/cycle_000003.tmp
  echo garbage > stages/.runCyclic.work/checkpoint_000002.tmp/spheres.vtp
fi
[ -d stages/runCyclic ] && fail "a killed run left a stages/runCyclic"
if [ -s stages/.runCyclic.work/latest ]; then
  kept=$(cat stages/.runCyclic.work/latest)
  # a fresh start would delete the checkpoint: refused unless -overwrite, and the checkpoint stays
  expect 3 "checkpoint.*is kept.*-resume" -- "${cyclic[@]}"
  [ -d "stages/.runCyclic.work/$kept" ] || fail "runCyclic without -resume deleted the checkpoint $kept"
  # a resume with another -set value would mix settings: refused, naming the key
  expect 1 "load.amplitude: 350 at the checkpoint, 351 now" -- "${cyclic[@]}" -resume -set load.amplitude=351
  [ -d "stages/.runCyclic.work/$kept" ] || fail "a refused resume deleted the checkpoint $kept"
fi
for attempt in 1 2 3; do
  "${cyclic[@]}" -resume > log.resumed 2>&1 && break
  fail "runCyclic -resume failed: $(tail -5 log.resumed)"
done
grep -q "resuming from\|no checkpoint to resume from" log.resumed || fail "the resumed run does not say where it resumed from"
for f in reference/*.vtp; do
  cmp -s "$f" "stages/runCyclic/$(basename "$f")" || fail "stages/runCyclic/$(basename "$f") differs after kill and resume"
done
for f in samples.csv cycles.csv monitors.csv; do
  cmp -s "reference/$f" "postProcessing/runCyclic/$f" || fail "postProcessing/runCyclic/$f differs after kill and resume"
done
[ "$(ls stages/runCyclic/snapshots)" = "$(ls reference/snapshots)" ] || fail "the snapshots differ after kill and resume"
[ -d stages/.runCyclic.work ] && fail "the work folder was not removed after the run"

# the applied load is the formula's, at the time of each row
awk -F, -v f0=350 -v f=$frequency -v t0="$(awk -F, -v f=$frequency 'NR==2 {printf "%.17g", $1 - $2 / f}' postProcessing/runCyclic/samples.csv)" \
  'NR > 1 { t = $1 - t0; want = f0 * (-1 - sin(2 * 3.141592653589793 * f * t - 3.141592653589793 / 2));
            d = $3 - want; if (d < 0) d = -d; if (d > 1e-6 * f0) bad++; if ($4 != 4 * $3) bad++ }
       END { exit bad > 0 }' postProcessing/runCyclic/samples.csv || fail "the load column is not F0 (-1 - sin(2 pi f t - pi/2))"

# the rails hold the sleeper's roll about its long axis (x) and its yaw, not its tilt about the track axis;
# free (a loose block) it turns about every axis
# (the rotation is read from quaternions: round-off of 1e-14 rad about the held axes)
awk -F, 'function abs(v) { return v < 0 ? -v : v }
         NR > 1 { if (abs($6) > 1e-10 || abs($8) > 1e-10) turned++; if (abs($7) > 1e-6) tilted++ }
         END { exit !(turned == 0 && tilted > 0) }' \
  postProcessing/runCyclic/samples.csv || fail "under sleeper.restraint = rails the sleeper turned about x or z, or never tilted about y"
mv postProcessing/runCyclic postProcessing/runCyclic.rails
mv stages/runCyclic stages/runCyclic.rails
"${cyclic[@]}" -set load.cycles=1 -set creep.baseline=none -set sleeper.restraint=free > log.free 2>&1 || fail "the free-sleeper run failed: $(tail -5 log.free)"
awk -F, 'function abs(v) { return v < 0 ? -v : v }
         NR > 1 { if (abs($6) > 1e-6) rolled++; if (abs($8) > 1e-6) yawed++ } END { exit !(rolled > 0 && yawed > 0) }' \
  postProcessing/runCyclic/samples.csv || fail "under sleeper.restraint = free the sleeper never turned about x and z"
rm -rf postProcessing/runCyclic stages/runCyclic
mv postProcessing/runCyclic.rails postProcessing/runCyclic
mv stages/runCyclic.rails stages/runCyclic

# breakage analysis counts the engine's break records as the run's per-mode counters do
"$bin/analyseBreakage" -case . "${test[@]}" > log.analyseBreakage 2>&1 || fail "analyseBreakage failed"
read -r tension shear < <(awk -F, 'END { print $7, $8 }' postProcessing/runCyclic/cycles.csv)
[ "$(awk -F, 'NR == 2 { print $2 }' postProcessing/analyseBreakage/table2.csv)" = "$tension" ] || fail "tension breaks: analysis and run disagree"
[ "$(awk -F, 'NR == 3 { print $2 }' postProcessing/analyseBreakage/table2.csv)" = "$shear" ] || fail "shear breaks: analysis and run disagree"
[ "$(awk -F, 'END { print $7 }' postProcessing/analyseBreakage/perCycle.csv)" = "$((tension + shear))" ] || fail "per-cycle breaks do not add up"

# a breakage zone: only the particles near the sleeper stay breakable, the others run as rigid bodies and
# are written back as the clusters they were (the same spheres, bonds and clumps as the input); its box
# is in the stage for ParaView and analyseBreakage reports the breaks at its boundary. A zone that holds
# no particle (a box above the bed) or a malformed box is refused naming the key, and leaves the stage as it was.
zone=("${cyclic[@]}" -overwrite -set creep.baseline=none -set breakage.zone=nearSleeper)
before=$(md5sum < stages/runCyclic/stageInfo)
expect 1 "breakage.zoneBox.*outside the bed" -- "${zone[@]}" -set breakage.zone=box -set "breakage.zoneBox=-1 -1 5 1 1 6"
expect 1 "breakage.zoneBox.*six numbers" -- "${zone[@]}" -set breakage.zone=box -set "breakage.zoneBox=-1 -1 5"
[ "$(md5sum < stages/runCyclic/stageInfo)" = "$before" ] || fail "a refused breakage zone changed the runCyclic stage"
"${zone[@]}" -set breakage.zoneMargin=0.02 -set breakage.zoneDepth=0.03 > log.zone 2>&1 || fail "runCyclic with a breakage zone failed: $(tail -5 log.zone)"
grep "particles breakable in the breakage zone" log.zone || fail "the run does not say how many particles the breakage zone holds"
grep -q "[1-9][0-9]* rigid outside it" log.zone || fail "no particle ran rigid outside the breakage zone"
[ -s stages/runCyclic/breakageZone.vtp ] || fail "the stage has no breakageZone.vtp"
[ "$("$bin/checkStage" stages/runCyclic | head -1)" = "$("$bin/checkStage" stages/voidSleeper | head -1)" ] ||
  fail "the run with a breakage zone did not write the clusters back: $("$bin/checkStage" stages/runCyclic | head -1)"
"$bin/analyseBreakage" -case . -overwrite "${test[@]}" > log.zoneBreakage 2>&1 || fail "analyseBreakage after a zone run failed: $(tail -5 log.zoneBreakage)"
grep "^breakage zone: " log.zoneBreakage || fail "analyseBreakage does not report the breaks at the zone's boundary"
grep -q "^zoneTooSmall = " stages/analyseBreakage/stageInfo || fail "analyseBreakage's stageInfo has no zoneTooSmall"

# lateral push: the parts sum to the total, and halving the rate changes the resistance by less than
# 20 %. On this small bed a contact that starts hits with a force of about v sqrt(k m) (6 N at 6 mm/s
# for a 20 g particle), as large as the resistance itself, so the check needs slow pushes: 0.4 mm at
# 6.25 and 3.125 mm/s, reported at 0.2 mm (measured: 3.21 N and 2.79 N, 13 %; see doc/loadTests.md).
push=("$bin/pushLateral" -case . -threads "${BDEM_TEST_THREADS:-2}" -overwrite "${test[@]}" -set push.displacement=0.0004 -set report.displacement=0.0002
      -set report.window=0.0002 -set push.samples=40)
"${push[@]}" -set push.rate=$pushRate > log.push 2>&1 || fail "pushLateral failed: $(tail -5 log.push)"
awk -F, 'NR > 1 { d = $8; if (d < 0) d = -d; t = $3; if (t < 0) t = -t; if (d > 1e-9 * t + 1e-9) bad++ } END { exit bad > 0 }' \
  postProcessing/pushLateral/resistance.csv || fail "the resistance parts do not sum to the push force"
fast=$(awk -F, 'NR == 2 { print $2 }' postProcessing/pushLateral/summary.csv)
if [ "$sanitizers" = 1 ]; then
  echo "under the sanitizers: the push rate comparison is left to the Release pass"
else
  "${push[@]}" -set push.rate=0.003125 > log.pushSlow 2>&1 || fail "the slower push failed: $(tail -5 log.pushSlow)"
  slow=$(awk -F, 'NR == 2 { print $2 }' postProcessing/pushLateral/summary.csv)
  echo "resistance at 0.2 mm: $fast N at 6.25 mm/s, $slow N at 3.125 mm/s"
  awk -v a="$fast" -v b="$slow" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; exit !(d < 0.2) }' ||
    fail "halving the push rate changed the resistance by 20 % or more ($fast N against $slow N)"
fi
# rigid particles for the push (breakage not measured): the clusters come back in the written state,
# with every bond as it was, and the face split still sums to the push force. With a checkpoint every 4
# samples, killed at a random moment and resumed, it ends as the uninterrupted push did (the rigid form
# is made again from the input on resume).
rigidPush=()
for a in "${push[@]}"; do [ "$a" = -overwrite ] || rigidPush+=("$a"); done
rigidPush+=(-set push.rate=0.05 -set push.particles=rigid -set output.checkpointEvery=4)
"${rigidPush[@]}" -overwrite > log.pushRigid 2>&1 || fail "the rigid push failed: $(tail -5 log.pushRigid)"
mkdir -p referencePush
cp stages/pushLateral/*.vtp postProcessing/pushLateral/resistance.csv referencePush/
rm -rf stages/pushLateral postProcessing/pushLateral
checkpoints=$(grep -c '^checkpoint after' log.pushRigid)
[ "$checkpoints" -ge 4 ] || fail "the rigid push wrote $checkpoints checkpoints, fewer than the 4 the kill needs"
killAtCheckpoint log.pushKilled '^checkpoint after' 0 $((checkpoints / 2)) "${rigidPush[@]}"
[ "$killedStatus" = 137 ] || fail "pushLateral was not killed inside the run (exit $killedStatus)"
if [ -s stages/.pushLateral.work/latest ]; then
  kept=$(cat stages/.pushLateral.work/latest)
  expect 3 "checkpoint.*is kept.*-resume" -- "${rigidPush[@]}"
  expect 1 "push.rate: 0.05 at the checkpoint, 0.06 now" -- "${rigidPush[@]}" -resume -set push.rate=0.06
  [ -d "stages/.pushLateral.work/$kept" ] || fail "a refused resume of the push deleted the checkpoint $kept"
fi
"${rigidPush[@]}" -resume > log.pushResumed 2>&1 || fail "pushLateral -resume failed: $(tail -5 log.pushResumed)"
grep -q "resuming from\|no checkpoint to resume from" log.pushResumed || fail "the resumed push does not say where it resumed from"
for f in referencePush/*.vtp; do
  cmp -s "$f" "stages/pushLateral/$(basename "$f")" || fail "stages/pushLateral/$(basename "$f") differs after kill and resume"
done
cmp -s referencePush/resistance.csv postProcessing/pushLateral/resistance.csv || fail "the resistance curve differs after kill and resume"
[ -d stages/.pushLateral.work ] && fail "the push's work folder was not removed after the run"
grep -q "pushed as rigid bodies" log.pushRigid || fail "the rigid push did not convert the particles"
[ "$("$bin/checkStage" stages/pushLateral | head -1)" = "$("$bin/checkStage" stages/voidSleeper | head -1)" ] ||
  fail "the rigid push changed the spheres, bonds or clumps of the state it wrote"
awk -F, 'NR > 1 { d = $8; if (d < 0) d = -d; t = $3; if (t < 0) t = -t; if (d > 1e-9 * t + 1e-9) bad++ } END { exit bad > 0 }' \
  postProcessing/pushLateral/resistance.csv || fail "the rigid push's parts do not sum to the push force"
[ "$failures" = 0 ] && echo "load tests: all checks passed"
exit "$failures"

#!/usr/bin/env bash
# Numerical stability at the extremes of the fidelity knobs, at the tool level, on a copy of the normal
# tutorial after its -test run (the tutorialBed fixture). Refused outright (exit 1, naming the key and
# its range, no stage changed): a step at or above the critical one, a frequency beyond the declared
# range, a negative stiffness. Every other extreme must either run stably (exit 0, finite tables, the
# energy ledger closing to 5 % of the boundary work) or be stopped by the engine's guards with their
# diagnostic (exit 2, "stopped at step", no stage left). Prints what each extreme did.
# Usage: extremes.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/voidSleeper" ] || { echo "FAIL: $source has no voidSleeper stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/case/stages"
cp -r "$source/constant" "$source/system" "$work/case/"
for s in generateGradation voidSleeper; do cp -r "$source/stages/$s" "$work/case/stages/"; done
cd "$work/case" || exit 1
. "$here/../support/expect.sh"
. "$here/../support/finiteCsv.sh"
test=(-set run.preset=test)

# one cycle at 100 Hz from the voided bed, nothing but the tables
# the loaded run alone: its stability is what is checked (the creep baseline is apps.loadTests')
cyclic=("$bin/runCyclic" -case . -threads "${BDEM_TEST_THREADS:-2}" -overwrite "${test[@]}" -set creep.baseline=none -set load.frequency=100 -set load.cycles=1
        -set output.samplesPerCycle=10 -set output.snapshotEvery=0 -set output.checkpointEvery=0)
pack=("$bin/packBed" -case . -threads "${BDEM_TEST_THREADS:-2}" -overwrite "${test[@]}" -set rain.maxTime=0.03 -set compaction.maxTime=0.01
      -set relax.maxTime=0.01 -set relax.ratio=100)

before=$(cat stages/*/stageInfo | md5sum)
expect 1 "run.timeStepSafety.*(0, 1)" -- "${cyclic[@]}" -set run.timeStepSafety=1
expect 1 "run.timeStepSafety.*(0, 1)" -- "${cyclic[@]}" -set run.timeStepSafety=1.5
expect 1 "load.frequency.*(0, 10000)" -- "${cyclic[@]}" -set load.frequency=20000
expect 1 "ballast.normalStiffness.*(0, inf)" -- "${pack[@]}" -set ballast.normalStiffness=-1e8
expect 1 "packing.timeStepSafety.*(0, 1)" -- "${pack[@]}" -set packing.timeStepSafety=1
[ "$(cat stages/*/stageInfo | md5sum)" = "$before" ] || fail "a refused run changed a stage"

# stableOrStopped NAME TABLE RESIDUAL_COLUMN WORK_COLUMN STAGE -- COMMAND...: exit 0 with a finite TABLE
# whose energy residual stays within 5 % of the largest boundary work (or 1e-9 J; columns 0: no ledger
# to check), or exit 2 with the guards' diagnostic and no STAGE
stableOrStopped() {
  local name="$1" table="$2" residual="$3" boundary="$4" stage="$5"
  shift 6
  local out code
  out=$("$@" 2>&1)
  code=$?
  if [ "$code" = 0 ]; then
    if csvHasNonFinite "$table"; then fail "$name: exit 0 but $table holds a non-finite value"; return; fi
    local verdict="ok (finite)"
    [ "$residual" != 0 ] && verdict=$(awk -F, -v r="$residual" -v w="$boundary" 'NR > 1 { a = $r < 0 ? -$r : $r; b = $w < 0 ? -$w : $w
      if (a > worst) worst = a; if (b > work) work = b }
      END { printf "%s residual %.3g J of work %.3g J", (worst <= 0.05 * work + 1e-9) ? "ok" : "bad", worst, work }' "$table")
    echo "$name: ran stably ($verdict)"
    case "$verdict" in ok*) ;; *) fail "$name: the energy ledger does not close: $verdict" ;; esac
  elif [ "$code" = 2 ]; then
    echo "$name: stopped by the guards: $(echo "$out" | grep -m1 -o "stopped at step.*" | cut -c1-160)"
    grep -q "stopped at step" <<<"$out" || fail "$name: exit 2 without the guards' diagnostic"
    [ -d "stages/$stage" ] && fail "$name: a stopped run left stages/$stage"
  else
    fail "$name: exit $code (expected 0 or 2): $(echo "$out" | tail -5)"
  fi
  rm -rf "stages/$stage" "postProcessing/$stage"
}
samples=postProcessing/runCyclic/samples.csv
phases=postProcessing/packBed/phases.csv
stableOrStopped "safety 0.95" $samples 21 19 runCyclic -- "${cyclic[@]}" -set run.timeStepSafety=0.95
stableOrStopped "load x100" $samples 21 19 runCyclic -- "${cyclic[@]}" -set load.amplitude=35000
# contact stiffness is a property of the bed, so its extremes are packings: short phases that need not
# converge (relax.ratio = 100), since stability, not convergence, is the question; phases.csv has no
# energy columns, so finiteness is the check there
stableOrStopped "soft contacts (kn = ks = 1e5 N/m)" $phases 0 0 packBed -- "${pack[@]}" \
  -set ballast.normalStiffness=1e5 -set ballast.shearStiffness=1e5
# Under the sanitizers (BDEM_UNDER_SANITIZERS=1, Alltest's second pass) the runs above cover the paths (a
# stable run, the guards stopping a load and a packing); the rest repeat them for longer (the stiff
# packing 10 times as many steps) and are left to the Release pass.
if [ "${BDEM_UNDER_SANITIZERS:-0}" = 1 ]; then
  echo "under the sanitizers: load x10, 200 Hz, the stiff contacts and the packing safety 0.95 are left to the Release pass"
else
  stableOrStopped "load x10 (3.5 kN per fastener)" $samples 21 19 runCyclic -- "${cyclic[@]}" -set load.amplitude=3500
  stableOrStopped "200 Hz, 2 cycles" $samples 21 19 runCyclic -- "${cyclic[@]}" -set load.frequency=200 -set load.cycles=2
  stableOrStopped "stiff contacts (kn = ks = 1e10 N/m)" $phases 0 0 packBed -- "${pack[@]}" \
    -set ballast.normalStiffness=1e10 -set ballast.shearStiffness=1e10
  stableOrStopped "packing safety 0.95" $phases 0 0 packBed -- "${pack[@]}" -set packing.timeStepSafety=0.95
fi
[ "$failures" = 0 ] && echo "every extreme ran stably or was stopped with a diagnostic"
exit "$failures"

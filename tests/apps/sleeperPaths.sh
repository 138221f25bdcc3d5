#!/usr/bin/env bash
# placeSleeper along each path of its relaxation that once wrote past the end of the engine's ledger
# (rigid particles with the fill trimmed early; bonded particles with density scaling), on a copy of the
# normal tutorial after its -test run (the tutorialBed fixture), cut short by loose equilibrium targets
# (the paths are the same). Each must end with exit 0 and a stage whose state loads and is finite; under
# the sanitizers (Alltest's second pass) this is the check that found the heap overruns.
# Usage: sleeperPaths.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/packBed" ] || { echo "FAIL: $source has no packBed stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"
mkdir -p "$work/case/stages"
cp -r "$source/constant" "$source/system" "$work/case/"
cp -r "$source/stages/generateGradation" "$source/stages/packBed" "$work/case/stages/"
cd "$work/case" || exit 1
# on the bed's criteria alone: a sleeper at rest and a calm bed at the same check are not in 0.5 s's reach
short=(-set run.preset=test -threads "${BDEM_TEST_THREADS:-2}" -set relax.ratio=1 -set relax.maxTime=0.5 -set run.kineticDecay=0.9
       -set relax.sleeperSpeed=0)
for path in "-set fill.maxTime=0.001" "-set relax.particles=bonded -set relax.densityScaling=4" \
            "-set relax.particles=bonded -set relax.densityScaling=4 -set removal.rule=anySphere"; do
  read -r -a extra <<<"$path"
  expect 0 "^End" -- "$bin/placeSleeper" -case . -overwrite "${short[@]}" "${extra[@]}"
  "$bin/checkStage" stages/placeSleeper > "$work/check" 2>&1 || fail "placeSleeper $path: the stage does not load: $(cat "$work/check")"
  "$bin/voidSleeper" -case . -overwrite -set run.preset=test -threads "${BDEM_TEST_THREADS:-2}" -set relax.ratio=1 -set relax.maxTime=0.5 \
    -set run.kineticDecay=0.9 > "$work/log.void" 2>&1 || fail "voidSleeper after placeSleeper $path failed: $(tail -3 "$work/log.void")"
done
[ "$failures" = 0 ] && echo "sleeper paths: all ended with a stage that loads"
exit "$failures"

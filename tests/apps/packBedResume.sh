#!/usr/bin/env bash
# packBed's checkpoints, on a copy of the normal tutorial's gradation stage (the tutorialBed fixture), at
# the test preset with a short rain and a checkpoint every 20 checks:
#   - checkpoints change nothing: the bed packed with them is bit-identical to one packed without;
#   - killed (SIGKILL) as it renames a checkpoint inside the rain, and at a random moment, it refuses
#     to start again without -resume (exit 3, the checkpoint kept) or with another setting (exit 1,
#     naming the key), and with -resume it goes on from where it stood and ends bit-identical to the
#     run that never stopped, leaving no work folder.
# Usage: packBedResume.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/generateGradation" ] || { echo "FAIL: $source has no generateGradation stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
[ -n "${BDEM_KEEP_WORK:-}" ] && echo "work folder: $work" || trap 'rm -rf "$work"' EXIT
mkdir -p "$work/pristine/stages"
cp -r "$source/constant" "$source/system" "$work/pristine/"
cp -r "$source/stages/generateGradation" "$work/pristine/stages/"
. "$here/../support/expect.sh"

# a rain of about 0.45 s simulated (the column's fall time; the ratio is never reached before it), the
# short phases after it, and a checkpoint every 20 checks of 50 steps
pack=("$bin/packBed" -case . -threads "${BDEM_TEST_THREADS:-2}" -set run.preset=test -set packing.checkInterval=50
      -set output.checkpointEvery=20 -set rain.maxTime=0.01 -set rain.ratio=1e-9 -set compaction.control=none
      -set relax.ratio=1 -set relax.maxTime=0.5 -set packing.kineticDecay=0.9)
fresh() { rm -rf "$work/case" && cp -r "$work/pristine" "$work/case" && cd "$work/case" || exit 1; }
sums() { cat stages/packBed/state.sums 2>/dev/null; }

fresh
BDEM_RENAME_TRACE="$work/trace" "${pack[@]}" > "$work/log.reference" 2>&1 || { fail "the reference packBed failed: $(tail -5 "$work/log.reference")"; exit 1; }
reference=$(sums)
[ ! -e stages/.packBed.work ] || fail "the work folder is left after a finished run"
written=$(grep -c '^checkpoint [0-9]*:' "$work/log.reference")
echo "reference: $written checkpoints"
[ "$written" -ge 6 ] || fail "only $written checkpoints in the reference run"

fresh
"${pack[@]}" -set output.checkpointEvery=0 > "$work/log.none" 2>&1 || fail "packBed without checkpoints within phases failed"
[ "$(sums)" = "$reference" ] || fail "the bed packed with checkpoints differs from the one packed without"

# resumed: the kill leaves a checkpoint, which is kept and refused, then continued
resumeAndCompare() {
  local what="$1"
  [ -f stages/.packBed.work/latest ] || { fail "$what: no checkpoint left"; return; }
  expect 3 "checkpoint.*is kept.*-resume" -- "${pack[@]}"
  expect 1 "relax.maxTime: 0.5 at the checkpoint, 0.6 now" -- "${pack[@]}" -resume -set relax.maxTime=0.6
  [ -f stages/.packBed.work/latest ] || fail "$what: a refused start deleted the checkpoint"
  "${pack[@]}" -resume > "$work/log.resumed" 2>&1 || { fail "$what: packBed -resume failed: $(tail -5 "$work/log.resumed")"; return; }
  grep -q "resuming from" "$work/log.resumed" || fail "$what: the resumed run does not say where it resumed from"
  [ "$(sums)" = "$reference" ] || fail "$what: the resumed bed differs from the uninterrupted one"
  [ ! -e stages/.packBed.work ] || fail "$what: the work folder is left after the resumed run"
}

# the rename that publishes the fourth checkpoint: the rain has run 3 x 20 checks by then
k=$(grep -n 'checkpoint_000004$' "$work/trace" | head -1 | cut -d: -f1)
if [ -z "$k" ]; then
  fail "no rename of the fourth checkpoint traced"
else
  fresh
  got=$( { BDEM_KILL_AT_RENAME=$k "${pack[@]}" > "$work/log.killed" 2>&1; echo $?; } 2>/dev/null )
  [ "$got" = 137 ] || fail "expected the kill at rename $k (exit 137), got $got"
  resumeAndCompare "killed at a checkpoint in the rain"
  grep -q "^rain: goes on from the checkpoint" "$work/log.resumed" || fail "the resumed run did not go on within the rain"
fi

# a kill at a random moment between a fifth and four fifths of the reference's wall time
seconds=$(awk -v s="$(sed -n 's/^packBed finished in .*(\([0-9.]*\) s).*/\1/p' "$work/log.reference")" \
              -v r="$RANDOM" 'BEGIN { printf "%.2f", s * (0.2 + 0.6 * r / 32767) }')
fresh
"${pack[@]}" > "$work/log.killed2" 2>&1 &
pid=$!
sleep "$seconds"
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
echo "killed after $seconds s: $(grep -c '^checkpoint [0-9]*:' "$work/log.killed2") checkpoints written"
if [ -f stages/.packBed.work/latest ]; then resumeAndCompare "killed after $seconds s"
else fail "no checkpoint after $seconds s"; fi

[ "$failures" = 0 ] && echo "packBedResume: checkpoints change nothing, and two kills resumed to the same bed"
exit "$failures"

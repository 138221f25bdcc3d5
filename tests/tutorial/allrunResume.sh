#!/usr/bin/env bash
# allrunResume.sh SOURCE_DIR BIN_DIR WORK_DIR: a tutorial's Allrun killed as a whole (SIGKILL to its process
# group, as a closed terminal or a lost machine would) while runCyclic runs, after its first checkpoint;
# Allrun again must run runCyclic again with -resume (it says so; runCyclic's log says where it resumed)
# and end with the same runCyclic state as the uninterrupted run of the tutorialBed fixture, then finish
# the case. A copy of the fixture's normal case up to voidSleeper is used; the fixture is not touched.
set -uo pipefail
src="$1" bin="$2" fixture="$3/tutorials/normal"
. "$(cd "$(dirname "$0")" && pwd)/../support/expect.sh"
[ -f "$fixture/stages/runCyclic/state.sums" ] || { echo "FAIL: $fixture has no runCyclic stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$src/tutorials/normal" "$work/normal"
cd "$work/normal" || exit 1
BDEM_DIR="$src" ./Allclean > /dev/null
mkdir -p stages
for s in generateGradation packBed placeSleeper voidSleeper; do
  cp -r "$fixture/stages/$s" stages/ && cp "$fixture/log.$s" . || { echo "FAIL: copying the fixture's $s"; exit 1; }
done
cp -r "$fixture/postProcessing" . && rm -rf postProcessing/{runCyclic,pushLateral,analyseBreakage}
cp "$fixture/tutorialSize" .
export BDEM_DIR="$src" BDEM_BIN="$bin"

setsid ./Allrun -test > log.firstAllrun 2>&1 &
group=$!
for _ in $(seq 1 1200); do [ -s stages/.runCyclic.work/latest ] && break; sleep 0.1; done
[ -s stages/.runCyclic.work/latest ] || fail "runCyclic wrote no checkpoint within 120 s: $(tail -3 log.firstAllrun)"
kill -9 -- "-$group" 2>/dev/null
wait "$group" 2>/dev/null
# a process killed in the middle of a write may take a moment to end (then it is gone or a zombie, whose
# lock the next tool takes over)
holder=$(awk '{print $1}' stages/.lock 2>/dev/null)
for _ in $(seq 1 100); do
  state=$(sed 's/.*) //' "/proc/$holder/stat" 2>/dev/null | cut -c1)
  [ -z "$state" ] || [ "$state" = Z ] && break
  sleep 0.1
done
[ -f stages/runCyclic/stageInfo ] && fail "runCyclic had finished before the kill; nothing was resumed"
[ -f log.runCyclic.running ] || fail "the killed runCyclic left no log.runCyclic.running mark"

./Allrun -test > log.secondAllrun 2>&1 || fail "Allrun after the kill exited $?: $(tail -5 log.secondAllrun)"
grep -q "Running runCyclic again.*stopped before it finished.*-resume" log.secondAllrun ||
  fail "Allrun did not run the stopped runCyclic again with -resume: $(grep runCyclic log.secondAllrun)"
grep -q "^resuming from .*checkpoint_" log.runCyclic || fail "runCyclic did not resume from its checkpoint: $(head -20 log.runCyclic)"
cmp -s stages/runCyclic/state.sums "$fixture/stages/runCyclic/state.sums" ||
  fail "the resumed runCyclic ended in another state than the uninterrupted one"
for tool in pushLateral analyseBreakage; do [ -f "stages/$tool/stageInfo" ] || fail "Allrun did not go on to $tool"; done
[ -e log.runCyclic.running ] && fail "the mark stayed after runCyclic finished"
[ -e log.runCyclic.stopped ] && fail "the stopped run's log stayed after the run finished"
# one log for the run made in two pieces: the stopped piece's banner, then the resumed piece's
[ "$(grep -c '^  command: runCyclic' log.runCyclic)" = 2 ] ||
  fail "log.runCyclic does not hold both pieces of the run: $(grep -c '^  command: runCyclic' log.runCyclic) banners"
grep -q "^---- stopped; run again on " log.runCyclic || fail "log.runCyclic does not mark where the run was stopped"
[ "$failures" = 0 ] && echo "allrunResume: Allrun killed during runCyclic, run again: resumed from the checkpoint, same state"
exit "$((failures > 0))"

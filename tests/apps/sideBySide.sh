#!/usr/bin/env bash
# sideBySide.sh SOURCE_DIR: etc/RunFunctions' runSideBySide, which tutorials/Allrun uses to run the support
# cases side by side, on stand-in cases that sleep and record when they run: no more than AT_ONCE run at
# a time, all of them run even when one fails, the failure is reported with the case's name and the
# end of its log (exit 1), each case's lines carry its name and stay in CASE/log.Allrun; runTool passes
# BDEM_THREADS on as -threads and runs a stopped tool again (with -resume where it takes it);
# casesAtOnce refuses a count that is not a whole number of at least 1.
set -uo pipefail
src="$1"
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../support/expect.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
BDEM_DIR="$src"
. "$src/etc/RunFunctions"

for c in a b c d e; do
  mkdir "$c"
  {
    echo '#!/usr/bin/env bash'
    echo 'cd "$(dirname "$0")" || exit 1'
    echo "echo \"start \$(date +%s%N)\" >> ../timeline"
    echo "echo \"$c says \$*\""
    echo 'sleep 1'
    echo "echo \"end \$(date +%s%N)\" >> ../timeline"
    [ "$c" = b ] && echo 'echo "b went wrong"; exit 3'
    echo 'exit 0'
  } > "$c/Allrun"
  chmod +x "$c/Allrun"
done
out=$(runSideBySide 2 "a b c d e" -test 2>&1); code=$?
[ "$code" = 1 ] || fail "a failing case: runSideBySide returned $code, expected 1"
grep -q "b failed (exit 3)" <<<"$out" || fail "the failed case is not named with its exit code: $out"
grep -q "b went wrong" <<<"$out" || fail "the end of the failed case's log is not shown: $out"
for c in a c d e; do
  grep -q "^$c: $c says -test$" <<<"$out" || fail "$c's lines are not printed with its name in front: $out"
  grep -q "^$c says -test$" "$c/log.Allrun" || fail "$c/log.Allrun does not hold $c's lines"
done
[ "$(grep -c start timeline)" = 5 ] || fail "not every case ran: $(cat timeline)"
# the most cases running at once, from the start and end instants
most=$(sort -k2,2n -k1,1r timeline | awk '$1 == "start" {n++; if (n > m) m = n} $1 == "end" {n--} END {print m}')
[ "$most" = 2 ] || fail "$most cases ran at once, expected 2 (AT_ONCE)"
ls ./*/.allrunStatus >/dev/null 2>&1 && fail "status files left behind"

rm -f timeline
out=$(runSideBySide 1 "a c" 2>&1) || fail "runSideBySide of cases that succeed returned non-zero: $out"
most=$(sort -k2,2n -k1,1r timeline | awk '$1 == "start" {n++; if (n > m) m = n} $1 == "end" {n--} END {print m}')
[ "$most" = 1 ] || fail "AT_ONCE 1: $most cases ran at once"

# BDEM_THREADS reaches the tool as -threads
mkdir -p bin tool
printf '#!/usr/bin/env bash\necho "fakeTool $*"\n' > bin/fakeTool
chmod +x bin/fakeTool
(cd tool && PATH="$work/bin:$PATH" BDEM_THREADS=1 runTool fakeTool >/dev/null) ||
  fail "runTool fakeTool failed"
grep -q -- "-threads 1" tool/log.fakeTool || fail "BDEM_THREADS=1 did not reach the tool: $(cat tool/log.fakeTool)"
rm tool/log.fakeTool
(cd tool && PATH="$work/bin:$PATH" runTool fakeTool >/dev/null)
grep -q -- "-threads" tool/log.fakeTool && fail "without BDEM_THREADS the tool got -threads: $(cat tool/log.fakeTool)"

# a run that was stopped (its .running mark left behind) runs again, with -resume where the tool takes
# it, and its log then holds both pieces; a finished run is skipped; a failed one leaves log.NAME.failed and no mark
printf '#!/usr/bin/env bash\n[ "$1" = -help ] && { echo "  -resume  continue from the last checkpoint"; exit 0; }\necho "resumable $*"\n' > bin/resumableTool
printf '#!/usr/bin/env bash\n[ "$1" = -help ] && exit 0\necho "plain $*"\n' > bin/plainTool
printf '#!/usr/bin/env bash\n[ "$1" = -help ] && exit 0\necho "broken $*"; exit 4\n' > bin/brokenTool
chmod +x bin/resumableTool bin/plainTool bin/brokenTool
for t in resumableTool plainTool; do
  echo "half a run" > "tool/log.$t"; : > "tool/log.$t.running"
  said=$(cd tool && PATH="$work/bin:$PATH" runTool "$t") || fail "runTool $t after a stopped run failed"
  grep -q "again.*stopped before it finished" <<<"$said" || fail "runTool $t does not say the run before was stopped: $said"
  [ -f "tool/log.$t.running" ] && fail "runTool $t left its .running mark after a finished run"
  # one log for the run in two pieces: the stopped piece, the mark where it stopped, the new run's output
  [ "$(head -n 1 "tool/log.$t")" = "half a run" ] || fail "log.$t does not begin with the stopped piece: $(cat "tool/log.$t")"
  grep -q "^---- stopped; run again on " "tool/log.$t" || fail "log.$t does not mark where the run was stopped"
  tail -n 1 "tool/log.$t" | grep -q "^${t%Tool} " || fail "log.$t does not end with the new run's output: $(cat "tool/log.$t")"
  [ -e "tool/log.$t.stopped" ] && fail "log.$t.stopped stayed after the run finished"
done
grep -q -- "-resume" tool/log.resumableTool || fail "a stopped tool that takes -resume was not resumed: $(cat tool/log.resumableTool)"
grep -q -- "-resume" tool/log.plainTool && fail "-resume given to a tool that does not take it: $(cat tool/log.plainTool)"
said=$(cd tool && PATH="$work/bin:$PATH" runTool plainTool)
grep -q "^Skipping plainTool" <<<"$said" || fail "a finished run is not skipped: $said"
# a tool that dies of a signal was stopped, not failed: its mark stays for the next run
printf '#!/usr/bin/env bash\n[ "$1" = -help ] && exit 0\nkill -9 $$\n' > bin/killedTool
chmod +x bin/killedTool
(cd tool && PATH="$work/bin:$PATH" runTool killedTool >/dev/null 2>&1)
[ -f tool/log.killedTool.running ] && [ -f tool/log.killedTool ] || fail "a killed tool's mark or log is gone: $(ls tool)"
(cd tool && PATH="$work/bin:$PATH" runTool brokenTool >/dev/null 2>&1)
[ -f tool/log.brokenTool.failed ] && [ ! -f tool/log.brokenTool.running ] && [ ! -f tool/log.brokenTool ] ||
  fail "a failed tool's logs: $(ls tool)"

# a failed run that left a checkpoint in its work folder goes on from it (with -resume), one without does not
rm -f tool/log.resumableTool
mkdir -p tool/stages/.resumableTool.work && echo checkpoint_000001 > tool/stages/.resumableTool.work/latest
: > tool/log.resumableTool.failed
said=$(cd tool && PATH="$work/bin:$PATH" runTool resumableTool) || fail "runTool after a failed run with a checkpoint failed"
grep -q "failed and left a checkpoint" <<<"$said" || fail "runTool does not say it goes on from the failed run's checkpoint: $said"
grep -q -- "-resume" tool/log.resumableTool || fail "a failed run's checkpoint was not resumed: $(cat tool/log.resumableTool)"
rm -f tool/log.plainTool
mkdir -p tool/stages/.plainTool.work && echo checkpoint_000001 > tool/stages/.plainTool.work/latest
(cd tool && PATH="$work/bin:$PATH" runTool plainTool >/dev/null) || fail "runTool plainTool with a work folder failed"
grep -q -- "-resume" tool/log.plainTool && fail "-resume given to a tool that does not take it: $(cat tool/log.plainTool)"

[ "$(BDEM_CASES_AT_ONCE=3 casesAtOnce 4)" = 3 ] || fail "BDEM_CASES_AT_ONCE=3 is not taken"
[ "$(BDEM_CASES_AT_ONCE=9 casesAtOnce 4)" = 4 ] || fail "more cases at once than cases"
for bad in 0 two -1; do
  expect 1 "BDEM_CASES_AT_ONCE=$bad: expected a whole number of at least 1" -- env BDEM_CASES_AT_ONCE=$bad bash -c ". '$src/etc/RunFunctions'; casesAtOnce 4"
done
[ "$failures" = 0 ] && echo "sideBySide: at most AT_ONCE cases at once, failures named, logs kept, threads passed"
exit "$((failures > 0))"

#!/usr/bin/env bash
# A SIGKILL at each rename of each tool's commit (the stage's two renames and the two that publish its
# postProcessing folder), at the checkpoints of every tool that simulates (and runCyclic's snapshots), and
# at every rename of the tools that do not simulate (their file writes too), on a copy of the normal
# tutorial after its -test run
# (the tutorialBed fixture). Every tool runs with -overwrite over its existing stage, the path that has
# the most renames. The kill points come from the product's own rename function (BDEM_RENAME_TRACE lists
# them, BDEM_KILL_AT_RENAME=N kills before the Nth). After each kill:
#   - the next tool to start (here one given a bad -set, so it stops right after its recovery) leaves the
#     killed tool's stage whole: the old one or the new one, never none, and its postProcessing folder is
#     that stage's (same commit id); no other stage changed; nothing temporary is left;
#   - the killed tool run again (all but generateGradation and analyseBreakage with -resume) ends with the same state as an
#     uninterrupted run.
# Usage: killBattery.sh BIN_DIR WORK_DIR [TOOL...]   (default: every tool, or those in $BDEM_KILL_TOOLS)
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
shift 2
tools=("$@")
# BDEM_KILL_TOOLS="a b" narrows it (the sanitizer pass of Alltest, where a simulating tool runs slower)
[ "${#tools[@]}" -gt 0 ] || read -r -a tools <<<"${BDEM_KILL_TOOLS:-generateGradation packBed placeSleeper voidSleeper runCyclic pushLateral analyseBreakage}"
[ -d "$source/stages/analyseBreakage" ] || { echo "FAIL: $source has no analyseBreakage stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
[ -n "${BDEM_KEEP_WORK:-}" ] && echo "work folder: $work" || trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"
mkdir -p "$work/pristine/stages"
cp -r "$source/constant" "$source/system" "$work/pristine/"
cp -r "$source/stages/"[!.]* "$work/pristine/stages/"
# the fixture's postProcessing folders, published by their stages
cp -r "$source/postProcessing" "$work/pristine/"

# each tool at the test preset, cut short where a run is long: the renames are the same (placeSleeper's
# relaxation on the bed's criteria alone: waiting for the sleeper to be at rest held every run to its
# 0.5 s limit, 225 s of the battery's 265 s, with the same 7 kill points)
test=(-set run.preset=test -threads "${BDEM_TEST_THREADS:-2}")
fastArgs() {
  case "$1" in
    packBed) echo "-set rain.maxTime=0.01 -set rain.ratio=1 -set compaction.control=none -set relax.ratio=1" \
                  "-set relax.maxTime=0.5 -set packing.kineticDecay=0.9" ;;
    placeSleeper) echo "-set fill.maxTime=0.01 -set relax.ratio=1 -set relax.maxTime=0.5 -set run.kineticDecay=0.9 -set relax.sleeperSpeed=0" ;;
    runCyclic) echo "-set load.frequency=1000 -set load.cycles=2 -set output.samplesPerCycle=4" ;;
    pushLateral) echo "-set push.displacement=0.0002 -set report.displacement=0.0001 -set report.window=0.0001 -set push.samples=10" \
                      "-set output.checkpointEvery=3" ;;
  esac
}
# a stage's content, for comparing runs: its state checksums (or its file digests, for stages without one)
content() { if [ -f "$1/state.sums" ]; then cat "$1/state.sums"; else grep '^checksum ' "$1/stageInfo"; fi; }
commitOf() { sed -n 's/^stageInfoChecksum = //p' "$1" 2>/dev/null; }
others() { for s in stages/*/; do s=${s%/}; [ "$s" = "stages/$1" ] || echo "$s $(content "$s" | md5sum)"; done; }

total=0
for tool in "${tools[@]}"; do
  read -r -a extra <<<"$(fastArgs "$tool")"
  run=("$bin/$tool" -case . -overwrite "${test[@]}" "${extra[@]}")
  case "$tool" in packBed|placeSleeper|voidSleeper|runCyclic|pushLateral) run+=(-resume) ;; esac
  # the uninterrupted reference, listing its renames
  rm -rf "$work/case" && cp -r "$work/pristine" "$work/case" && cd "$work/case" || exit 1
  oldContent=$(content "stages/$tool")
  BDEM_RENAME_TRACE="$work/trace" "${run[@]}" > "$work/log.reference" 2>&1 ||
    { fail "$tool: the uninterrupted run failed: $(tail -5 "$work/log.reference")"; continue; }
  newContent=$(content "stages/$tool")
  renames=$(wc -l < "$work/trace")
  [ "$renames" -gt 2 ] || fail "$tool: only $renames renames traced"
  # Kill points: every rename of the quick tools. For the tools that simulate, the first rename into
  # each kind of place outside a temporary folder: a checkpoint, a snapshot, `latest`, the commit's two
  # renames and the publish's two (kinds compare the paths with their numbers taken out). The renames
  # inside a temporary folder leave a folder that is never read, as the quick tools' kills show.
  case "$tool" in
    generateGradation|voidSleeper|analyseBreakage) points=$(seq 1 "$renames") ;;
    *) points=$(awk '{ kind = $2; gsub(/[0-9]+/, "N", kind)
                       if (kind !~ /\.(partial|tmp)-?N?\// && !(kind in seen)) { seen[kind] = 1; print $1 } }' "$work/trace") ;;
  esac
  count=0
  for k in $points; do
    count=$((count + 1))
    rm -rf "$work/case" && cp -r "$work/pristine" "$work/case" && cd "$work/case" || exit 1
    before=$(others "$tool")
    # in a subshell whose stderr is dropped: bash's "Killed" notice, not the tool's output (in the log)
    got=$( { BDEM_KILL_AT_RENAME=$k "${run[@]}" > "$work/log.killed" 2>&1; echo $?; } 2>/dev/null )
    [ "$got" = 137 ] || { fail "$tool: rename $k/$renames: expected the kill (exit 137), got $got: $(tail -3 "$work/log.killed")"; continue; }
    # the next tool to start recovers the case (this one stops after that, at its bad -set)
    "$bin/analyseBreakage" -case . -set no.such=1 > "$work/log.recover" 2>&1
    now=$(content "stages/$tool" 2>/dev/null)
    [ "$now" = "$oldContent" ] || [ "$now" = "$newContent" ] ||
      fail "$tool: rename $k/$renames: after recovery stages/$tool is neither the old stage nor the new one ($(cat "$work/log.recover" | grep -i stage | head -3))"
    [ -n "$(commitOf "stages/$tool/stageInfo")" ] && [ "$(commitOf "postProcessing/$tool/commit")" = "$(commitOf "stages/$tool/stageInfo")" ] ||
      fail "$tool: rename $k/$renames: postProcessing/$tool does not belong to stages/$tool after recovery"
    [ "$(others "$tool")" = "$before" ] || fail "$tool: rename $k/$renames: another stage changed"
    leftovers=$(ls -a stages postProcessing | grep -E '\.(old|partial|tmp)-' | tr '\n' ' ')
    [ -z "$leftovers" ] || fail "$tool: rename $k/$renames: left after recovery: $leftovers"
    # and the killed tool, run again, completes as the uninterrupted run did: after every kill for the quick
    # tools and those that resume, for the others after the kill between the commit's two renames
    case "$tool" in
      generateGradation|voidSleeper|analyseBreakage|packBed|placeSleeper|runCyclic|pushLateral) ;;
      *) [ "$(sed -n "${k}p" "$work/trace")" = "$k ./stages/$tool" ] || continue ;;
    esac
    "${run[@]}" > "$work/log.again" 2>&1 || { fail "$tool: rename $k/$renames: the run after the kill failed: $(tail -3 "$work/log.again")"; continue; }
    [ "$(content "stages/$tool")" = "$newContent" ] || fail "$tool: rename $k/$renames: the run after the kill differs from the uninterrupted one"
    [ "$(commitOf "postProcessing/$tool/commit")" = "$(commitOf "stages/$tool/stageInfo")" ] ||
      fail "$tool: rename $k/$renames: postProcessing/$tool does not belong to the stage after the run again"
    [ ! -e "stages/.$tool.work" ] || fail "$tool: rename $k/$renames: the $tool work folder is left after the run"
  done
  rm -f "$work/trace"
  echo "$tool: killed at $count of its $renames renames"
  total=$((total + count))
done
[ "$failures" = 0 ] && echo "kill battery: $total kill points, all recovered"
exit "$failures"

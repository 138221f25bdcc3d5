#!/usr/bin/env bash
# The checkpoints of packBed, placeSleeper and voidSleeper (the endsHanging voids), on a copy of the
# normal tutorial's stages (the tutorialBed fixture), at the test preset cut short, with a checkpoint every
# 20 checks of 50 steps (200 for voidSleeper). For each tool:
#   - checkpoints change nothing: its stage is bit-identical to one made with checkpoints only at the
#     phase ends;
#   - killed (SIGKILL) as it renames its fourth checkpoint (inside the rain, the fill or the first
#     relaxation), and (packBed, placeSleeper) at a random moment in the first half of its checkpoints, it refuses to start again without
#     -resume (exit 3, the checkpoint kept) or with another setting (exit 1, naming the key); with
#     -resume it goes on from where it stood and ends bit-identical to the run that never stopped,
#     leaving no work folder;
#   - (placeSleeper) a relaxation that failed at its time limit goes on, resumed with that limit raised,
#     to the stage the raised limit gives from the start; a lowered limit, or a raised one that a phase
#     done before the checkpoint had ended at, is refused.
# Usage: stageResume.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/placeSleeper" ] || { echo "FAIL: $source has no placeSleeper stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
[ -n "${BDEM_KEEP_WORK:-}" ] && echo "work folder: $work" || trap 'rm -rf "$work"' EXIT
mkdir -p "$work/pristine/stages"
cp -r "$source/constant" "$source/system" "$work/pristine/"
cp -r "$source/stages/generateGradation" "$source/stages/packBed" "$source/stages/placeSleeper" "$work/pristine/stages/"
. "$here/../support/expect.sh"
. "$here/../support/killAtCheckpoint.sh"

common=(-case . -threads "${BDEM_TEST_THREADS:-2}" -set run.preset=test)
# packBed: a rain of about 0.45 s simulated (the column's fall time; its ratio is never reached before),
# short phases after it. placeSleeper: a fill of its fall time and 0.05 s more, a short relaxation (on
# the bed's criteria alone: a sleeper at rest and a bed calm at the same check are not in 0.5 s's reach).
# voidSleeper: the endsHanging voids, relaxed as rigid particles and then bonded (the defaults).
argsOf() {
  case "$1" in
    packBed) echo "-set output.checkpointEvery=20 -set packing.checkInterval=50 -set rain.maxTime=0.01 -set rain.ratio=1e-9 -set compaction.control=none" \
                  "-set relax.ratio=1 -set relax.maxTime=0.5 -set packing.kineticDecay=0.9" ;;
    placeSleeper) echo "-set output.checkpointEvery=20 -set run.checkInterval=50 -set fill.maxTime=0.05 -set fill.ratio=1e-9 -set relax.ratio=1" \
                       "-set relax.maxTime=0.5 -set run.kineticDecay=0.9 -set relax.sleeperSpeed=0" ;;
    voidSleeper) echo "-set output.checkpointEvery=200 -set void.case=endsHanging -set run.checkInterval=50 -set relax.maxTime=2" ;;
  esac
}
firstPhase() { case "$1" in packBed) echo rain ;; placeSleeper) echo fill ;; voidSleeper) echo relax ;; esac; }
# a time limit may be raised on resume (below), not lowered: lowering one is the change refused here
changedSetting() { case "$1" in packBed) echo "relax.maxTime=0.4 relax.maxTime: 0.5 at the checkpoint, 0.4 now" ;;
                                placeSleeper) echo "fill.maxTime=0.04 fill.maxTime: 0.05 at the checkpoint, 0.04 now" ;;
                                voidSleeper) echo "relax.maxTime=1.5 relax.maxTime: 2 at the checkpoint, 1.5 now" ;; esac; }
fresh() { rm -rf "$work/case" && cp -r "$work/pristine" "$work/case" && cd "$work/case" || exit 1; }
sums() { cat "stages/$1/state.sums" 2>/dev/null; }

# resumeAndCompare TOOL WHAT: the kill left a checkpoint, which is kept and refused, then continued
resumeAndCompare() {
  local tool="$1" what="$2" change message
  read -r change message <<<"$(changedSetting "$tool")"
  [ -f "stages/.$tool.work/latest" ] || { fail "$tool, $what: no checkpoint left"; return; }
  expect 3 "checkpoint.*is kept.*-resume" -- "${run[@]}"
  expect 1 "$message" -- "${run[@]}" -resume -set "$change"
  [ -f "stages/.$tool.work/latest" ] || fail "$tool, $what: a refused start deleted the checkpoint"
  "${run[@]}" -resume > "$work/log.resumed" 2>&1 || { fail "$tool, $what: -resume failed: $(tail -5 "$work/log.resumed")"; return; }
  grep -q "resuming from" "$work/log.resumed" || fail "$tool, $what: the resumed run does not say where it resumed from"
  # a saved state holds no thread count, so a resumed phase must be given the run's own
  local threads="${BDEM_TEST_THREADS:-2}" phases
  phases=$(grep -E '^[a-z]+: .* s simulated, .* on [0-9]+ threads?$' "$work/log.resumed")
  [ -n "$phases" ] || fail "$tool, $what: the resumed run logs no phase with its thread count"
  grep -v -E " on $threads threads?\$" <<<"$phases" && fail "$tool, $what: a resumed phase ran on another thread count than -threads $threads"
  [ "$(sums "$tool")" = "$reference" ] || fail "$tool, $what: the resumed stage differs from the uninterrupted one"
  [ ! -e "stages/.$tool.work" ] || fail "$tool, $what: the work folder is left after the resumed run"
}

# raisedLimit: placeSleeper's relaxation (0.015 s here) given 0.008 s fails (exit 2) and leaves its last
# checkpoint within the phase; resumed with relax.maxTime raised to the reference's 0.5 s it goes on there
# and ends bit-identical to the reference. Raising fill.maxTime is refused: the fill had ended at its limit.
raisedLimit() {
  fresh
  expect 2 "relax: .*raise relax.maxTime" -- "${run[@]}" -set relax.maxTime=0.008
  [ -f stages/.placeSleeper.work/latest ] || { fail "placeSleeper at its time limit left no checkpoint"; return; }
  [ ! -e stages/placeSleeper ] || fail "placeSleeper at its time limit wrote its stage"
  expect 1 "the fill phase ended at its time limit.*fill.maxTime is raised" -- "${run[@]}" -resume -set relax.maxTime=0.008 -set fill.maxTime=0.06
  expect 1 "relax.maxTime: 0.008 at the checkpoint, 0.004 now.*not lowered" -- "${run[@]}" -resume -set relax.maxTime=0.004
  "${run[@]}" -resume > "$work/log.raised" 2>&1 || { fail "the resume with a raised relax.maxTime failed: $(tail -5 "$work/log.raised")"; return; }
  grep -q "^-resume: a raised time limit, .*relax.maxTime: 0.008 at the checkpoint, 0.5 now" "$work/log.raised" ||
    fail "the resume does not log the raised limit"
  grep -q "^relax: goes on from the checkpoint" "$work/log.raised" || fail "the resume with a raised limit did not go on within the relaxation"
  [ "$(sums placeSleeper)" = "$reference" ] && echo "placeSleeper: failed at relax.maxTime = 0.008 s, resumed with 0.5 s: bit-identical to the reference" ||
    fail "placeSleeper resumed with a raised limit differs from the run given that limit from the start"
}

# Under the sanitizers (Alltest's second pass) packBed and placeSleeper: every step of the chain's code
# (voidSleeper's passes add the skipping of passes done, which the Release pass checks).
tools=(packBed placeSleeper voidSleeper)
[ "${BDEM_UNDER_SANITIZERS:-0}" = 1 ] && tools=(packBed placeSleeper)
for tool in "${tools[@]}"; do
  read -r -a extra <<<"$(argsOf "$tool")"
  run=("$bin/$tool" "${common[@]}" "${extra[@]}")
  phase=$(firstPhase "$tool")
  # the case holds the tool's input stages (the fixture's), not its own
  rm -rf "$work/pristine/stages/$tool"
  case "$tool" in
    placeSleeper) cp -r "$source/stages/packBed" "$work/pristine/stages/" ;;
    voidSleeper) cp -r "$source/stages/placeSleeper" "$work/pristine/stages/" ;;
  esac

  fresh
  BDEM_RENAME_TRACE="$work/trace" "${run[@]}" > "$work/log.reference" 2>&1 || { fail "$tool: the reference run failed: $(tail -5 "$work/log.reference")"; continue; }
  reference=$(sums "$tool")
  [ ! -e "stages/.$tool.work" ] || fail "$tool: the work folder is left after a finished run"
  written=$(grep -c '^checkpoint [0-9]*:' "$work/log.reference")
  echo "$tool: $written checkpoints in the uninterrupted run"
  [ "$written" -ge 6 ] || fail "$tool: only $written checkpoints in the uninterrupted run"
  # not under the sanitizers: its C++ paths (the chain's refusal, the relaxation's end at its limit and its
  # resume) run there in the unit tests, at a small part of this block's cost under them
  [ "$tool" = placeSleeper ] && [ "${BDEM_UNDER_SANITIZERS:-0}" != 1 ] && raisedLimit

  fresh
  "${run[@]}" -set output.checkpointEvery=0 > "$work/log.none" 2>&1 || fail "$tool without checkpoints within phases failed"
  [ "$(sums "$tool")" = "$reference" ] || fail "$tool: the stage made with checkpoints differs from the one made without"

  # the rename that publishes the fourth checkpoint: the first phase has run 3 x 20 checks by then
  k=$(grep -n 'checkpoint_000004$' "$work/trace" | head -1 | cut -d: -f1)
  if [ -z "$k" ]; then
    fail "$tool: no rename of the fourth checkpoint traced"
  else
    fresh
    got=$( { BDEM_KILL_AT_RENAME=$k "${run[@]}" > "$work/log.killed" 2>&1; echo $?; } 2>/dev/null )
    [ "$got" = 137 ] || fail "$tool: expected the kill at rename $k (exit 137), got $got"
    resumeAndCompare "$tool" "killed at a checkpoint in the $phase"
    grep -q "^$phase: goes on from the checkpoint" "$work/log.resumed" || fail "$tool: the resumed run did not go on within the $phase"
  fi

  [ "$tool" = voidSleeper ] && continue # its runs are long: the kill at a checkpoint is enough
  # a kill at a random moment in the first half of the checkpoints
  fresh
  killAtCheckpoint "$work/log.killed2" '^checkpoint [0-9]*:' 1 $((written / 2)) "${run[@]}"
  [ "$killedStatus" = 137 ] || fail "$tool: not killed inside the run (exit $killedStatus)"
  if [ -f "stages/.$tool.work/latest" ]; then resumeAndCompare "$tool" "killed at a random moment"
  else fail "$tool: no checkpoint left by the kill at a random moment"; fi
done

[ "$failures" = 0 ] && echo "stageResume: checkpoints change nothing, and every kill resumed to the same stage"
exit "$failures"

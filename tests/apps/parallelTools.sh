#!/usr/bin/env bash
# The tools under MPI (mpirun -np N <tool> -parallel) give the serial run's stage to the bit, for any N:
# on copies of the normal tutorial's stages (the tutorialBed fixture, made serially at the test preset),
# packBed on 2 processes, placeSleeper on 3, voidSleeper on 2, runCyclic on 4 and pushLateral on 3 each
# write a stage identical to the serial one (every file but the provenance, the phase timings and the
# wall-time columns). runCyclic on 2 processes killed (SIGKILL on process 0) as it writes a checkpoint and
# resumed on 3 ends identical too. -parallel without mpirun, and mpirun without -parallel, are refused by
# name and write nothing.
# Usage: parallelTools.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$(cd "$1" && pwd)" source="$2/tutorials/normal"
[ -d "$source/stages/pushLateral" ] || { echo "FAIL: $source has no pushLateral stage (tutorial.normal runs first)"; exit 1; }
command -v mpirun >/dev/null || { echo "mpirun not found: skipped"; exit 77; }
work=$(mktemp -d)
[ -n "${BDEM_KEEP_WORK:-}" ] && echo "work folder: $work" || trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"
export PATH="$bin:$PATH"
# CI runs as root; Open MPI refuses that unless told, and more processes than cores unless told
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
common=(-case . -threads 1 -set run.preset=test)

inputOf() {
  case "$1" in
    packBed) echo generateGradation ;; placeSleeper) echo "generateGradation packBed" ;;
    voidSleeper) echo "generateGradation packBed placeSleeper" ;;
    runCyclic|pushLateral) echo "generateGradation packBed placeSleeper voidSleeper" ;;
  esac
}
caseFor() { # caseFor NAME TOOL: a case holding the input stages of TOOL
  local c="$work/$1"
  mkdir -p "$c/stages"
  cp -r "$source/constant" "$source/system" "$c/"
  for s in $(inputOf "$2"); do cp -r "$source/stages/$s" "$c/stages/"; done
  echo "$c"
}
# a CSV without its wall-time columns (the only numbers that depend on the machine)
withoutWallTime() {
  awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k !~ /wall time/) keep[k] = 1 }
           { line = ""; for (k = 1; k <= NF; ++k) if (k in keep) line = line $k ","; print line }' "$1"
}
sameStage() { # sameStage CASE TOOL WHAT
  local a="$source/stages/$2" b="$1/stages/$2" f differ=0
  [ -d "$b" ] || { fail "$3: no stage $2 written"; return; }
  for f in $(cd "$a" && find . -type f | sort); do
    case "$f" in
      ./stageInfo|./postProcessing/phases.csv) ;;
      *.csv) cmp -s <(withoutWallTime "$a/$f") <(withoutWallTime "$b/$f") || { fail "$3: $2/$f differs from the serial run's"; differ=1; } ;;
      *) cmp -s "$a/$f" "$b/$f" || { fail "$3: $2/$f differs from the serial run's"; differ=1; } ;;
    esac
  done
  [ "$differ" = 0 ] && echo "ok: $3 gives the serial stage to the bit"
  grep -q "^processes" "$b/stageInfo" 2>/dev/null || grep -q "processes" "$b/stageInfo" || fail "$3: the stage does not record its processes"
}

for run in "packBed 2" "placeSleeper 3" "voidSleeper 2" "runCyclic 4" "pushLateral 3"; do
  set -- $run
  c=$(caseFor "$1-np$2" "$1")
  start=$SECONDS
  (cd "$c" && mpirun -np "$2" "$1" "${common[@]}" -parallel > "log.$1" 2>&1) || { fail "$1 on $2 processes exited $?: $(tail -5 "$c/log.$1")"; continue; }
  echo "$1 on $2 processes: $((SECONDS - start)) s"
  sameStage "$c" "$1" "$1 on $2 processes"
done

# killed on 2 processes while it writes a checkpoint, resumed on 3
c=$(caseFor runCyclic-resume runCyclic)
(cd "$c" && BDEM_KILL_AT_RENAME=3 mpirun -np 2 runCyclic "${common[@]}" -parallel > log.killed 2>&1)
code=$?
[ "$code" != 0 ] || fail "runCyclic with BDEM_KILL_AT_RENAME=3 ran to the end (exit 0)"
[ -d "$c/stages/runCyclic" ] && fail "runCyclic killed on 2 processes left a stage"
(cd "$c" && mpirun -np 3 runCyclic "${common[@]}" -resume -parallel > log.resumed 2>&1) || fail "runCyclic -resume on 3 processes exited $?: $(tail -5 "$c/log.resumed")"
grep -q -i "checkpoint" "$c/log.resumed" || fail "the resumed runCyclic does not say it went on from a checkpoint"
sameStage "$c" runCyclic "runCyclic killed on 2 processes and resumed on 3"

# refused: -parallel without mpirun, mpirun without -parallel; nothing written
c=$(caseFor refused voidSleeper)
expect 1 "mpirun -np N voidSleeper -parallel" -- bash -c "cd '$c' && voidSleeper ${common[*]} -parallel"
expect 1 "without -parallel" -- bash -c "cd '$c' && mpirun -np 2 voidSleeper ${common[*]}"
[ -d "$c/stages/voidSleeper" ] && fail "a refused run wrote stages/voidSleeper"

[ "$failures" = 0 ] && echo "parallelTools: all checks passed"
exit $((failures > 0))

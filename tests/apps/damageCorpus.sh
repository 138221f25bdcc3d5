#!/usr/bin/env bash
# Damaged stage files, as a disk, a copy or an editor leaves them, read by the tool that takes the stage
# as input, on a copy of the normal tutorial after its -test run (the tutorialBed fixture). Each file of
# each stage that a later tool reads (its state files, manifest, stageInfo, reports, one snapshot) is, in
# turn, cut to half, given one flipped byte near its start (the XML header of a state file), one near
# its end (the encoded data), emptied, or removed. Every one must give exit 1 with a message naming the
# damaged file, never a crash or another exit code, and must leave the stage the tool would write as it
# was.
# Usage: damageCorpus.sh BIN_DIR WORK_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="$1" source="$2/tutorials/normal"
[ -d "$source/stages/runCyclic" ] || { echo "FAIL: $source has no runCyclic stage (tutorial.normal runs first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$here/../support/expect.sh"
cp -r "$source" "$work/case"
cd "$work/case" || exit 1

consumerOf() {
  case "$1" in
    generateGradation) echo packBed ;;
    packBed) echo placeSleeper ;;
    placeSleeper) echo voidSleeper ;;
    voidSleeper) echo runCyclic ;;
    runCyclic) echo analyseBreakage ;;
  esac
}
flipByteAt() { # flipByteAt FILE OFFSET: one byte changed (a letter's case, a digit's neighbour)
  local old
  old=$(od -An -tu1 -j"$2" -N1 "$1" | tr -d ' ')
  printf "$(printf '\\%03o' $(((old ^ 0x21) & 0xff)))" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
damage() { # damage KIND FILE
  local size
  size=$(stat -c %s "$2")
  case "$1" in
    cut) truncate -s $((size / 2)) "$2" ;;
    flipNearStart) flipByteAt "$2" $((size > 120 ? 100 : size / 3)) ;;
    flipNearEnd) flipByteAt "$2" $((size * 3 / 4)) ;;
    empty) : > "$2" ;;
    removed) rm "$2" ;;
  esac
}

runs=0
for stage in generateGradation packBed placeSleeper voidSleeper runCyclic; do
  consumer=$(consumerOf "$stage")
  out=stages/$consumer
  files=$(cd "stages/$stage" && find . -type f ! -path './snapshots/*' | sed 's|^\./||' | sort)
  if [ -d "stages/$stage/snapshots" ]; then # the files of the first snapshot
    first=$(ls "stages/$stage/snapshots" | head -1)
    files+=" $(cd "stages/$stage" && find "snapshots/$first" -type f | sort)"
  fi
  for file in $files; do
    for kind in cut flipNearStart flipNearEnd empty removed; do
      cp -a "stages/$stage/$file" "$work/saved"
      before=$( [ -d "$out" ] && find "$out" -type f | sort | xargs md5sum)
      damage "$kind" "stages/$stage/$file"
      expect 1 "stages/$stage/$file\|stages/$stage': '$file'" -- "$bin/$consumer" -case . -overwrite -set run.preset=test
      [ "$( [ -d "$out" ] && find "$out" -type f | sort | xargs md5sum)" = "$before" ] ||
        fail "$consumer changed $out when stages/$stage/$file was damaged ($kind)"
      cp -a "$work/saved" "stages/$stage/$file"
      runs=$((runs + 1))
    done
  done
done
[ "$failures" = 0 ] && echo "damage corpus: $runs damaged files, each refused naming the file"
exit "$failures"

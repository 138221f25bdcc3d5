#!/usr/bin/env bash
# paraviewPictures.sh SOURCE_DIR BIN_DIR WORK_DIR: the study's pictures in real ParaView, from the finished
# tutorial cases (test preset). tutorials/compareCases renders each case through bdemView (the command a
# user runs): bdemView opens every stage that has a state and the runCyclic snapshot series, and writes
# model, voids, breaks and contactForces PNGs of the size asked, each showing something (tests/support/
# pngCheck.py reads them back); the report shows them. The displacement colouring renders too, and bad
# options are refused with exit 1 naming them. Without ParaView (the root that etc/setup/makeParaViewRoot
# makes, or a pvpython on PATH) the test says so and is reported skipped (exit 77), never passed.
set -uo pipefail
src="$1" bin="$2" work="$3"
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../support/paraview.sh"
. "$here/../support/expect.sh"
if ! paraviewFound; then
  echo "SKIPPED paraviewPictures: no ParaView (make one with etc/setup/makeParaViewRoot, or put pvpython on PATH)"
  exit 77
fi
out="$work/resultsPictures"
rm -rf "$out"
cd "$work/tutorials" || exit 1
BDEM_DIR="$src" BDEM_BIN="$bin" BDEM_PICTURES=1 ./compareCases "$out" > "$work/log.pictures" 2>&1 ||
  fail "compareCases with pictures exited $?: $(tail -3 "$work/log.pictures")"
cases=0
for c in normal endsHanging middleHanging endsAndMiddleHanging; do
  [ -f "$c/postProcessing/pushLateral/summary.csv" ] || continue
  cases=$((cases + 1))
  log="$out/pictures/$c.log"
  [ -d "$out/pictures/$c" ] || { fail "$c: no pictures: $(grep -v "^ *$" "$log" | tail -8)"; continue; }
  for state in "$c"/stages/*/spheres.vtp; do
    tool=$(basename "$(dirname "$state")")
    grep -q "^STAGE $tool spheres [1-9]" "$log" || fail "$c: bdemView did not open stages/$tool (or read no spheres from it)"
  done
  grep -q "^SERIES runCyclic/snapshots.pvd times [1-9]" "$log" || fail "$c: bdemView did not open the runCyclic snapshot series"
  python3 "$here/../support/pngCheck.py" 1200 750 "$out/pictures/$c"/{model,voids,breaks,contactForces}.png ||
    fail "$c: a picture is missing, of the wrong size or blank"
  for p in voids breaks contactForces; do
    grep -q "(pictures/$c/$p.png)" "$out/report.md" || fail "the report does not show pictures/$c/$p.png"
  done
done
[ "$cases" -gt 0 ] || fail "no finished tutorial case under $work/tutorials"
grep -q "(pictures/normal/model.png)" "$out/report.md" || fail "the report does not show the model picture"

# the spheres coloured by their displacement in the cyclic run (against the stage before it)
moved="$work/picturesMoved"
rm -rf "$moved"
"$bin/bdemView" -case normal -png "$moved" -stage runCyclic -colour displacement -size 640x400 > "$work/log.moved" 2>&1 ||
  fail "bdemView -colour displacement exited $?: $(tail -3 "$work/log.moved")"
grep -q "PICTURE .*view.png" "$work/log.moved" && python3 "$here/../support/pngCheck.py" 640 400 "$moved/view.png" ||
  fail "bdemView -colour displacement: no picture of the view"
grep -q "^COLOUR runCyclic displacement$" "$work/log.moved" ||
  fail "bdemView -colour displacement fell back to another colouring: $(grep '^COLOUR' "$work/log.moved")"
# bad options: exit 1, naming them
expect 1 "colour pink" -- "$bin/bdemView" -case normal -png "$moved" -colour pink
expect 1 "stage noSuchTool" -- "$bin/bdemView" -case normal -png "$moved" -stage noSuchTool
expect 1 "not a case with stages" -- "$bin/bdemView" -case "$work/noSuchCase" -png "$moved"
[ "$failures" = 0 ] && echo "paraviewPictures: the pictures of $cases cases rendered, read back and shown in the report"
exit "$((failures > 0))"

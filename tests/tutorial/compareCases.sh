#!/usr/bin/env bash
# compareCases.sh WORK_DIR SOURCE_DIR: after the four tutorial tests, tutorials/compareCases puts the cases
# side by side: summary.csv has one finite row per case, the report sets each case beside the reference
# study's values, and the figure-style plots are written (the pictures: tutorial.paraviewPictures).
set -uo pipefail
work="$1"
export BDEM_DIR="$2"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
cd "$work/tutorials" || exit 1
BDEM_PICTURES=0 ./compareCases "$work/results" || { echo "FAIL: compareCases exited $?"; exit 1; }
[ "$(tail -n +2 "$work/results/summary.csv" | wc -l)" = 4 ] || fail "summary.csv does not have a row for each of the four cases"
tail -n +2 "$work/results/summary.csv" | grep -iE '(^|,)(-?nan|-?inf)(,|$)' >/dev/null && fail "summary.csv holds a non-finite value"
[ -s "$work/results/report.md" ] || fail "report.md missing"
# the tutorials run the creep baseline (runCyclic's default): the net settlement is the settlement less the creep
awk -F, 'NR > 1 { d = $13 - ($2 - $12); if (d < 0) d = -d; if (!($12 == $12 + 0) || d > 1e-12) bad++ } END { exit bad > 0 }' "$work/results/summary.csv" ||
  fail "summary.csv: the net settlement is not the settlement less the creep: $(cat "$work/results/summary.csv")"
grep -q '| creep \[mm\] | net \[mm\] |' "$work/results/report.md" || fail "report.md has no creep and net settlement columns"
# beside the reference study: each case's row carries the paper's Table 2 and resistance, and normal support
# is 1 relative to itself
for row in "normal .* 495 / 573 / 1068 .* 13.576 | 1 | 1 |" "endsHanging .* 498 / 590 / 1088 .* 12.658 " \
           "middleHanging .* 460 / 525 / 985 .* 13.281 " "endsAndMiddleHanging .* 475 / 557 / 1032 .* 12.733 "; do
  grep -q "^| $row" "$work/results/report.md" || fail "report.md has no row '$row' beside the reference study"
done
if command -v gnuplot >/dev/null; then
  for png in fig8_meanContactForce fig9_settlement fig9b_netSettlement fig9c_creep fig11a_brokenTotal fig11b_brokenTension fig11c_brokenShear fig12_lateralResistance; do
    [ -s "$work/results/$png.png" ] || fail "$png.png missing"
  done
fi
# results that are not the committed stage's (here: a commit file of another run) are left out, said so
commit="$work/tutorials/endsHanging/postProcessing/runCyclic/commit"
cp "$commit" "$work/commit.saved"
sed -i 's/^stageInfoChecksum = .*/stageInfoChecksum = 0000000000000000/' "$commit"
out=$(BDEM_PICTURES=0 ./compareCases "$work/resultsWithout" 2>&1) || fail "compareCases failed with one case's results not committed: $out"
cp "$work/commit.saved" "$commit"
grep -q "endsHanging: postProcessing/runCyclic or pushLateral is not the result of the committed stage" <<<"$out" ||
  fail "compareCases did not say it left out the uncommitted results: $out"
[ "$(tail -n +2 "$work/resultsWithout/summary.csv" | cut -d, -f1 | tr '\n' ' ')" = "normal middleHanging endsAndMiddleHanging " ] ||
  fail "summary.csv with endsHanging's results not committed: $(cat "$work/resultsWithout/summary.csv")"
[ "$failures" = 0 ] && echo "compareCases: all checks passed"
exit "$failures"

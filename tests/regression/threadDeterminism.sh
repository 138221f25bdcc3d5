#!/usr/bin/env bash
# threadDeterminism.sh BIN_DIR: the packed test bed is bit-identical with one and with two threads, at the
# spectral step limit (its power iteration runs in a fixed order: the step does not depend on the threads).
set -uo pipefail
bin="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
small=(-set section.topWidth=0.2 -set section.thickness=0.06 -set section.cribHeight=0.04
       -set section.shoulderHeap=0.02 -set section.shoulderStart=0.05 -set section.modelLength=0.06
       -set run.stepLimit=spectral)
for threads in 1 2; do
  c="$work/t$threads"
  mkdir -p "$c/system" "$c/constant"
  touch "$c/system/generateGradationDict" "$c/system/packBedDict" "$c/constant/materials" "$c/constant/bedSection"
  "$bin/generateGradation" -case "$c" "${small[@]}" -set curve.file=specialGradeMidline -set clusters.maxSpheres=8 \
    >/dev/null || exit 1
  "$bin/packBed" -case "$c" "${small[@]}" -threads "$threads" -set relax.ratio=0.05 >"$c/log" 2>&1 ||
    { tail "$c/log"; exit 1; }
done
status=0
for f in spheres.vtp bonds.vtp contacts.vtp; do
  cmp -s "$work/t1/stages/packBed/$f" "$work/t2/stages/packBed/$f" || { echo "FAIL: $f differs between 1 and 2 threads"; status=1; }
done
[ "$status" = 0 ] && echo "packBed is bit-identical for 1 and 2 threads"
exit "$status"

#!/usr/bin/env bash
# peerBenchmark.sh SOURCE_DIR BUILD_DIR: bench/comparePeers.sh runs from a clean clone (our engine only,
# which needs no peer installed, on the rebuild-heavy pour that bench/makePour.py writes), prints its
# table, and the pour's final state, through 25 or so neighbour rebuilds, is the same for 1, 2 and 4 threads.
set -uo pipefail
src="$1"
build="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$src/bench/comparePeers.sh" -codes ours -workloads pour -steps 2000 -repeats 1 -threads "1 2 4" -build "$build" \
  -work "$work" >"$work/out" 2>&1 || { cat "$work/out"; echo "FAIL: comparePeers.sh exited $?"; exit 1; }
cat "$work/out"
status=0
grep -q "^1  [0-9.e+]*  [1-9][0-9]*  [0-9]*$" "$work/out" || { echo "FAIL: no row for 1 thread with rebuilds and memory"; status=1; }
rebuilds=$(awk '$1 == 1 && NF == 4 {print $3}' "$work/out")
[ "${rebuilds:-0}" -ge 10 ] || { echo "FAIL: the pour rebuilt its lists only ${rebuilds:-0} times in 2000 steps"; status=1; }
grep -q "^ours: the same final state (checksum) at every thread and process count" "$work/out" ||
  { echo "FAIL: the pour's final state differs between 1, 2 and 4 threads"; status=1; }
[ "$status" = 0 ] && echo "peerBenchmark: the pour rebuilt its lists $rebuilds times and ends the same at 1, 2 and 4 threads"
exit "$status"

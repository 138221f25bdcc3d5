#!/usr/bin/env bash
# compareWithLiggghts.sh: run the shared peer workload (../shared/bench/peers/WORKLOAD.md) in LIGGGHTS and
# in BallastDEM's benchWorkload, alternating, and print the median throughput of each, their ratio and
# the peak memory per sphere. Needs the Debian package liggghts (and openmpi for 2 ranks).
#
# usage: bench/compareWithLiggghts.sh [-steps N] [-repeats R] [-threads "1 2"] [-build DIR] [-work DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
steps=5000
repeats=3
threads="1 2"
build="$root/build"
work="$root/build/peerBench"
shared="${BDEM_SHARED:-$root/../shared}"
while [ $# -gt 0 ]; do
  case "$1" in
    -steps) steps=$2; shift 2 ;;
    -repeats) repeats=$2; shift 2 ;;
    -threads) threads=$2; shift 2 ;;
    -build) build=$2; shift 2 ;;
    -work) work=$2; shift 2 ;;
    *) echo "usage: $0 [-steps N] [-repeats R] [-threads \"1 2\"] [-build DIR] [-work DIR]" >&2; exit 1 ;;
  esac
done
command -v liggghts >/dev/null || { echo "liggghts not found: apt-get install liggghts" >&2; exit 1; }
bench="$build/bench/benchWorkload"
[ -x "$bench" ] || { echo "$bench not built: cmake --build $build" >&2; exit 1; }
data="$shared/bench/peers/data/settled_20k"
mkdir -p "$work"
cp "$shared"/bench/peers/liggghts/*.lig "$shared"/bench/peers/liggghts/in.* "$work/"
cd "$work"
if [ ! -f prep_20k.restart ]; then
  echo "preparing the LIGGGHTS restart (10000 untimed relaxation steps)..."
  liggghts -in in.prep -var data "$data.data" -var out prep_20k -var nrelax 10000 -log none >prep.log 2>&1
fi
mpi=(mpirun --allow-run-as-root --oversubscribe)

median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : 0.5 * (a[NR/2] + a[NR/2+1])}'; }
rss() { awk '/Maximum resident set size/ {print $6}' "$1"; }

printf '%-8s %-14s %-14s %-8s %-12s %-12s\n' threads ours_ss/s liggghts_ss/s ratio ours_B/sph lig_B/sph
for t in $threads; do
  : >ours.tp; : >lig.tp; : >ours.mem; : >lig.mem
  for r in $(seq "$repeats"); do
    if [ "$t" -eq 1 ]; then cmd=(liggghts); else cmd=("${mpi[@]}" -np "$t" liggghts); fi
    /usr/bin/time -v "${cmd[@]}" -in in.bench -var in prep_20k -var nsteps "$steps" -log none >lig.out 2>lig.time
    loop=$(awk '/^Loop time of/ {print $4}' lig.out)
    awk -v s="$loop" -v n="$steps" 'BEGIN {print 20000 * n / s}' >>lig.tp
    rss lig.time >>lig.mem
    /usr/bin/time -v "$bench" -input "$data.txt" -threads "$t" -steps "$steps" >ours.out 2>ours.time
    awk '/^throughput/ {print $2}' ours.out >>ours.tp
    rss ours.time >>ours.mem
  done
  o=$(median <ours.tp); l=$(median <lig.tp)
  om=$(median <ours.mem); lm=$(median <lig.mem)
  awk -v t="$t" -v o="$o" -v l="$l" -v om="$om" -v lm="$lm" \
    'BEGIN {printf "%-8s %-14.4g %-14.4g %-8.3f %-12.0f %-12.0f\n", t, o, l, o / l, om * 1024 / 20000, lm * 1024 / 20000}'
  grep checksum ours.out
done
echo "(median of $repeats alternating runs, $steps timed steps; memory is the peak resident set of the largest process)"

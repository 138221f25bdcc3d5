#!/usr/bin/env bash
# comparePeers.sh: BallastDEM's engine (benchWorkload) against LIGGGHTS 3.8 and LAMMPS on the same
# workloads, run alternately in one session, so that the figures compare as ratios on one machine:
#   static20k   the shared settled bed (../shared/bench/peers/WORKLOAD.md): contacts, walls, integration
#   static100k  five copies of it along x, alternate copies mirrored (the shared tile.py)
#   pour        bench/makePour.py: 20 000 spheres on a loose lattice with random velocities falling and
#               colliding under gravity, neighbour lists rebuilt every few tens of steps
# For each workload and thread/rank count it prints the median sphere-steps per second of each code,
# our ratio to each peer, the neighbour rebuilds in the timed steps and the peak resident memory per
# sphere (/usr/bin/time -v, the largest process); then each code's gain from 1 to 2 threads/ranks.
# The peers run with Open MPI ranks (their only way to use two cores), ours with OpenMP threads and, as
# the code oursMpi, with Open MPI processes of one thread each (benchWorkload -parallel; doc/parallel.md).
#
# usage: bench/comparePeers.sh [-workloads "static20k static100k pour"] [-codes "ours oursMpi liggghts lammps"]
#          [-threads "1 2"] [-repeats R] [-steps N] [-relax N] [-build DIR] [-work DIR]
# -steps sets every workload's timed steps (defaults 3000, 1000 and 3000); -relax the peers' untimed
# relaxation of the static beds before their timed steps (default 10000 for 20k, 2000 for 100k).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
workloads="static20k static100k pour"
codes="ours liggghts lammps"
threads="1 2"
repeats=3
steps=""
relax=""
build="$root/build"
work="$root/build/peerBench"
shared="${BDEM_SHARED:-$root/../shared}"
usage() { sed -n '/^# usage/,/^# -steps/p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 1; }
while [ $# -gt 0 ]; do
  [ $# -ge 2 ] || usage
  case "$1" in
    -workloads) workloads=$2 ;;
    -codes) codes=$2 ;;
    -threads) threads=$2 ;;
    -repeats) repeats=$2 ;;
    -steps) steps=$2 ;;
    -relax) relax=$2 ;;
    -build) build=$2 ;;
    -work) work=$2 ;;
    *) usage ;;
  esac
  shift 2
done
for w in $workloads; do
  case "$w" in static20k|static100k|pour) ;; *) echo "comparePeers.sh: unknown workload '$w' (static20k, static100k, pour)" >&2; exit 1 ;; esac
done
bench="$build/bench/benchWorkload"
[ -x "$bench" ] || { echo "comparePeers.sh: $bench is not built: cmake --build $build" >&2; exit 1; }
for c in $codes; do
  case "$c" in
    ours) ;;
    oursMpi) command -v mpirun >/dev/null || { echo "comparePeers.sh: mpirun not found: apt-get install openmpi-bin" >&2; exit 1; } ;;
    liggghts) command -v liggghts >/dev/null || { echo "comparePeers.sh: liggghts not found: apt-get install --no-install-recommends liggghts openmpi-bin" >&2; exit 1; } ;;
    lammps) command -v lmp >/dev/null || { echo "comparePeers.sh: lmp not found: apt-get install --no-install-recommends lammps openmpi-bin" >&2; exit 1; } ;;
    *) echo "comparePeers.sh: unknown code '$c' (ours, oursMpi, liggghts, lammps)" >&2; exit 1 ;;
  esac
done
if [[ " $workloads " == *" static"* ]] || [[ " ${codes/oursMpi/ours} " != " ours " ]]; then
  [ -f "$shared/bench/peers/data/settled_20k.txt" ] ||
    { echo "comparePeers.sh: the shared workload and decks are not at $shared/bench/peers (set BDEM_SHARED)" >&2; exit 1; }
fi

mkdir -p "$work/liggghts" "$work/lammps"
# -f: the shared decks are read-only, and a second run copies them again
[[ " $codes " == *" liggghts "* ]] && cp -f "$shared"/bench/peers/liggghts/* "$here"/peers/liggghts/in.* "$work/liggghts/"
[[ " $codes " == *" lammps "* ]] && cp -f "$shared"/bench/peers/lammps/* "$here"/peers/lammps/in.* "$work/lammps/"
cd "$work"
mpi=(mpirun --allow-run-as-root --oversubscribe)

# ---- the inputs of each workload: benchWorkload's text file, the box, the peers' data file ----------
dataOf() {
  case "$1" in
    static20k) echo "$shared/bench/peers/data/settled_20k" ;;
    static100k) echo "$work/settled_100k" ;;
    pour) echo "$work/pour_20k" ;;
  esac
}
spheresOf() { case "$1" in static100k) echo 100000 ;; *) echo 20000 ;; esac; }
stepsOf() { [ -n "$steps" ] && { echo "$steps"; return; }; case "$1" in static100k) echo 1000 ;; *) echo 3000 ;; esac; }
relaxOf() { [ -n "$relax" ] && { echo "$relax"; return; }; case "$1" in static100k) echo 2000 ;; *) echo 10000 ;; esac; }
boxOf() {
  case "$1" in
    static20k) cat "$shared/bench/peers/data/bed_20k.box" ;;
    static100k) cat "$work/settled_100k.box" ;;
    pour) cat "$work/pour_20k.box" ;;
  esac
}
for w in $workloads; do
  case "$w" in
    static100k) [ -f settled_100k.txt ] ||
      python3 "$shared/bench/peers/tile.py" "$shared/bench/peers/data/settled_20k.txt" "$shared/bench/peers/data/bed_20k.box" 5 settled_100k settled_100k.box >/dev/null ;;
    pour) [ -f pour_20k.txt ] || python3 "$here/makePour.py" pour_20k >/dev/null ;;
  esac
done

# The peers time the static beds from a restart after an untimed relaxation, so that their contact
# history is in place (WORKLOAD.md); the pour is timed from its first step in every code.
prepare() {
  local code=$1 w=$2 exe deck
  [ "$w" = pour ] && return 0
  [ -f "$code/prep_$w.restart" ] && return 0
  echo "preparing the $code restart of $w ($(relaxOf "$w") untimed steps)..." >&2
  if [ "$code" = liggghts ]; then exe=liggghts; else exe=lmp; fi
  (cd "$code" && "$exe" -in in.prep -var data "$(dataOf "$w").data" -var out "prep_$w" -var nrelax "$(relaxOf "$w")" -log none >"prep_$w.log" 2>&1)
}

# one timed run: prints "throughput rebuilds peakKiB"
runOnce() {
  local code=$1 w=$2 t=$3 n exe out
  n=$(stepsOf "$w")
  out="$work/run.out"
  if [ "$code" = ours ] || [ "$code" = oursMpi ]; then
    local launch=() threadsOf=$t
    [ "$code" = oursMpi ] && launch=("${mpi[@]}" -np "$t") threadsOf=1
    # shellcheck disable=SC2046
    # -spectral 0: the spectral step estimate after the timed steps would set the peak memory
    /usr/bin/time -v "${launch[@]}" "$bench" -input "$(dataOf "$w").txt" -box $(boxOf "$w") -threads "$threadsOf" -steps "$n" \
      -spectral 0 ${launch:+-parallel} >"$out" 2>"$work/run.time"
    cp "$out" "$work/$code.$w.$t.out"
    awk '/^throughput/ {tp = $2} /neighbour rebuilds/ {for (k = 1; k <= NF; ++k) if ($k == "rebuilds") rb = $(k + 1); sub(",", "", rb)}
         END {printf "%s %s ", tp, rb}' "$out"
  else
    if [ "$code" = liggghts ]; then exe=liggghts; else exe=lmp; fi
    local cmd=("$exe")
    [ "$t" -gt 1 ] && cmd=("${mpi[@]}" -np "$t" "$exe")
    if [ "$w" = pour ]; then
      (cd "$code" && /usr/bin/time -v "${cmd[@]}" -in in.pour -var data "$(dataOf "$w").data" -var nsteps "$n" -log none >"$out" 2>"$work/run.time")
    else
      (cd "$code" && /usr/bin/time -v "${cmd[@]}" -in in.bench -var in "prep_$w" -var nsteps "$n" -log none >"$out" 2>"$work/run.time")
    fi
    awk -v spheres="$(spheresOf "$w")" -v n="$n" '/^Loop time of/ {tp = spheres * n / $4} /^Neighbor list builds/ {rb = $NF}
         END {printf "%s %s ", tp, rb}' "$out"
  fi
  awk '/Maximum resident set size/ {print $6}' "$work/run.time"
}

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : 0.5 * (a[NR / 2] + a[NR / 2 + 1])}'; }

for w in $workloads; do
  for c in $codes; do [[ "$c" == ours* ]] || prepare "$c" "$w"; done
  spheres=$(spheresOf "$w")
  echo
  echo "== $w: $spheres spheres, $(stepsOf "$w") timed steps, median of $repeats alternating runs =="
  header="threads"
  for c in $codes; do header="$header ${c}_sphere-steps/s"; done
  # ratios only where ours ran beside the peers
  withOurs=0; [[ " $codes " == *" ours "* ]] && withOurs=1
  [ "$withOurs" = 1 ] && for c in $codes; do [ "$c" = ours ] || header="$header ours/$c"; done
  [[ " $codes " == *" oursMpi "* ]] && for c in $codes; do [[ "$c" == ours* ]] || header="$header oursMpi/$c"; done
  for c in $codes; do header="$header ${c}_rebuilds"; done
  for c in $codes; do header="$header ${c}_B/sphere"; done
  echo "$header"
  # repeats outermost, then thread counts, then codes: this machine's speed drifts over minutes, and
  # every ratio (between codes, and from 1 to 2 threads) must come from runs taken side by side
  for t in $threads; do for c in $codes; do : >"$c.$w.$t.tp"; : >"$c.$w.$t.rb"; : >"$c.$w.$t.mem"; done; done
  for r in $(seq "$repeats"); do
    for t in $threads; do
      for c in $codes; do
        read -r tp rb mem < <(runOnce "$c" "$w" "$t")
        echo "$tp" >>"$c.$w.$t.tp"; echo "$rb" >>"$c.$w.$t.rb"; echo "$mem" >>"$c.$w.$t.mem"
      done
    done
  done
  for t in $threads; do
    line="$t"
    for c in $codes; do line="$line $(median <"$c.$w.$t.tp")"; done
    [ "$withOurs" = 1 ] && for c in $codes; do
      [ "$c" = ours ] || line="$line $(awk -v o="$(median <ours.$w.$t.tp)" -v p="$(median <"$c.$w.$t.tp")" 'BEGIN {printf "%.3f", (p > 0 ? o / p : 0)}')"
    done
    [[ " $codes " == *" oursMpi "* ]] && for c in $codes; do
      [[ "$c" == ours* ]] || line="$line $(awk -v o="$(median <oursMpi.$w.$t.tp)" -v p="$(median <"$c.$w.$t.tp")" 'BEGIN {printf "%.3f", (p > 0 ? o / p : 0)}')"
    done
    for c in $codes; do line="$line $(median <"$c.$w.$t.rb")"; done
    for c in $codes; do line="$line $(awk -v m="$(median <"$c.$w.$t.mem")" -v n="$spheres" 'BEGIN {printf "%.0f", m * 1024 / n}')"; done
    echo "$line" | awk '{for (k = 1; k <= NF; ++k) printf "%s%s", ($k ~ /e[+]/ ? sprintf("%.4g", $k) : $k), (k < NF ? "  " : "\n")}'
  done
  set -- $threads
  if [ $# -ge 2 ]; then
    line="gain from $1 to $2:"
    for c in $codes; do
      line="$line $c $(awk -v a="$(median <"$c.$w.$1.tp")" -v b="$(median <"$c.$w.$2.tp")" 'BEGIN {printf "%.2fx", (a > 0 ? b / a : 0)}')"
    done
    echo "$line"
  fi
  ourCodes=""
  for c in $codes; do [[ "$c" == ours* ]] && ourCodes="$ourCodes $c"; done
  if [ -n "$ourCodes" ]; then
    for c in $ourCodes; do for t in $threads; do echo "$c at $t: $(grep '^time per phase' "$c.$w.$t.out")"; done; done
    [[ " $codes " == *" oursMpi "* ]] && for t in $threads; do
      grep -q '^messages' "oursMpi.$w.$t.out" && echo "oursMpi at $t: $(grep '^messages' "oursMpi.$w.$t.out")"
    done
    sums=$(for c in $ourCodes; do for t in $threads; do awk '/^checksum/ {print $2}' "$c.$w.$t.out"; done; done | sort -u | wc -l)
    if [ "$sums" -eq 1 ]; then echo "ours: the same final state (checksum) at every thread and process count";
    else echo "ours: THE FINAL STATE DIFFERS BETWEEN THREAD OR PROCESS COUNTS"; fi
  fi
done
echo
echo "(sphere-steps/s of the step loop only; memory is the peak resident set of the largest process; ours: OpenMP threads, oursMpi: MPI processes, the peers: MPI ranks)"

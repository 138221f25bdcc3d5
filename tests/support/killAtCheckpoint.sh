# Shared by the apps test scripts: source it, then call
#   killAtCheckpoint LOG PATTERN FIRST LAST COMMAND...
# to run COMMAND with its output in LOG and SIGKILL it at a random moment: 0 to 50 ms after its log has
# N lines matching PATTERN (its checkpoints), N drawn from FIRST..LAST (N = 0: once the tool has started).
# A kill timed by the wall clock instead (a fraction of an uninterrupted run's time) came after the end
# when the machine ran faster than it had during the reference run, so the stage was already written
# (CI, a push that took 1.4 s); counting checkpoints keeps the kill inside the run on any machine, as
# long as LAST leaves a few checkpoints after it.
killAtCheckpoint() {
  local log="$1" pattern="$2" first="$3" last="$4" pid n delay seen
  shift 4
  n=$((first + RANDOM % (last - first + 1)))
  delay=$(awk -v r="$RANDOM" 'BEGIN { printf "%.3f", 0.05 * r / 32767 }')
  : > "$log"
  "$@" > "$log" 2>&1 &
  pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    seen=$(grep -c -- "$pattern" "$log")
    if [ "$n" = 0 ]; then [ -s "$log" ] && break; else [ "$seen" -ge "$n" ] && break; fi
    sleep 0.02
  done
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  killedStatus=$?
  echo "killed $delay s after checkpoint $n (drawn from $first..$last): $(grep -c -- "$pattern" "$log") checkpoint(s) written (exit $killedStatus)"
}

# Shared by the apps tests that run the tool chain on one case of their own: set bin (the tools' folder),
# c (the case), toolOptions (an array every tool gets) and model (what the case is, for messages), source
# it after expect.sh, then
#   runOnCase TOOL [ARGS...]   run TOOL on the case on BDEM_TEST_THREADS threads (default 2), its output in
#                              $c/log.TOOL; a failure shows the log's end and ends the test
#   scene FIELD STAGE          one value of checkStage --print-scene for stages/STAGE
#   spheres STAGE              the number of spheres in stages/STAGE
runOnCase() {
  local tool="$1"
  shift
  "$bin/$tool" -case "$c" "${toolOptions[@]}" -threads "${BDEM_TEST_THREADS:-2}" "$@" >"$c/log.$tool" 2>&1 ||
    { tail "$c/log.$tool"; fail "$tool on $model"; exit 1; }
  grep "finished in" "$c/log.$tool"
}
scene() { "$bin/checkStage" "$c/stages/$2" --print-scene | awk -v k="$1" '{ for (i = 1; i < NF; ++i) if ($i == k) print $(i + 1) }'; }
spheres() { "$bin/checkStage" "$c/stages/$1" | awk '{ print $2 }'; }

# . paraview.sh: paraviewFound [ROOT] for the tests that need Debian's ParaView: true when the root that
# etc/setup/makeParaViewRoot makes (ROOT, default $BDEM_PARAVIEW_ROOT or /var/tmp/pvroot) is ready, after
# waiting for one that .ci/run is still making in the background (25 min at most), or a pvpython is on PATH.
paraviewFound() {
  local root=${1:-${BDEM_PARAVIEW_ROOT:-/var/tmp/pvroot}} waited=0
  while [ -f "$root/.building" ] && kill -0 "$(cat "$root/.building" 2>/dev/null)" 2>/dev/null && [ "$waited" -lt 1500 ]; do
    sleep 10; waited=$((waited + 10))
  done
  [ "$waited" -gt 0 ] && echo "waited $waited s for the ParaView root"
  { [ -x "$root/usr/bin/pvpython" ] && [ -f "$root/.ready" ]; } || command -v pvpython >/dev/null
}

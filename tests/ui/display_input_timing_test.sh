#!/usr/bin/env bash
# Input timing of the real window (display_input_timing.cpp) on a private Xvfb server.
#
#   display_input_timing_test.sh DRIVER
set -euo pipefail

driver=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/apparatus-input-timing.XXXXXX")
xvfb_pid=""
cleanup() {
  local rc=$?
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && wait "$xvfb_pid" 2>/dev/null || true
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

# -noreset: the test closes its window and opens another; a server that resets when its last
# client leaves would refuse connections for a moment then.
Xvfb -displayfd 3 -screen 0 640x480x24 -nolisten tcp -noreset 3>"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
for _ in $(seq 100); do [ -s "$work/display" ] && break; sleep 0.05; done
if ! [ -s "$work/display" ]; then
  echo "FAIL: Xvfb did not start: $(cat "$work/xvfb.log")" >&2
  exit 1
fi
export DISPLAY=":$(head -n1 "$work/display")"
"$driver" 6

#!/usr/bin/env bash
# UI test of the display side: a real GLFW window on a private Xvfb server, driven by xdotool
# like a participant would (slider drags, clicks, keys), then the stored results are checked.
#
#   display_ui_test.sh rating|2afc DRIVER LAYOUT_TOOL [SCREENSHOT_DIR]
# DRIVER runs the session (display_ui_driver, or `apparatus run --windowed` through a wrapper);
# LAYOUT_TOOL reads the presenter's layout file to find the controls.
set -euo pipefail

mode=$1
driver=$2
layout_tool=$3
shots=${4:-}

work=$(mktemp -d "${TMPDIR:-/tmp}/apparatus-ui.XXXXXX")
xvfb_pid=""
app_pid=""
cleanup() {
  local rc=$?
  # CONT first: a stopped session (the late-read drag below) would hold the TERM back.
  [ -n "$app_pid" ] && kill -CONT "$app_pid" 2>/dev/null || true
  [ -n "$app_pid" ] && kill "$app_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && wait "$xvfb_pid" 2>/dev/null || true
  if [ $rc -ne 0 ]; then
    echo "--- driver output"; cat "$work/driver.log" 2>/dev/null || true
    echo "--- last layout"; cat "$work/layout.json" 2>/dev/null || true
    echo "--- results"; cat "$work/results.json" 2>/dev/null || true
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# A private X server; -displayfd picks a free display number and reports it when ready.
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
for _ in $(seq 100); do [ -s "$work/display" ] && break; sleep 0.05; done
[ -s "$work/display" ] || fail "Xvfb did not start: $(cat "$work/xvfb.log")"
export DISPLAY=":$(head -n1 "$work/display")"
export APPARATUS_UI_LAYOUT="$work/layout.json"
[ -n "$shots" ] && export APPARATUS_SCREENSHOT_DIR="$shots"

"$driver" "$mode" "$work/results.json" >"$work/driver.log" 2>&1 &
app_pid=$!

ui() { "$layout_tool" "$APPARATUS_UI_LAYOUT" "$@"; }
wait_for() { ui wait "$@" || fail "waiting for screen $*"; }
point() { ui point "$@"; }
click() {
  local x y
  read -r x y < <(point "$1" "${2:-0.5}" "${3:-0.5}")
  xdotool mousemove "$x" "$y" sleep 0.05 click 1
}
# Presses on a slider at fraction $2 of its track, drags in steps to $3, releases.
drag() {
  local x0 y x1 _ i
  read -r x0 y < <(point "$1" "$2" 0.5)
  read -r x1 _ < <(point "$1" "$3" 0.5)
  xdotool mousemove "$x0" "$y" sleep 0.05 mousedown 1
  for i in 1 2 3 4 5; do
    xdotool mousemove $((x0 + (x1 - x0) * i / 5)) "$y" sleep 0.03
  done
  xdotool mouseup 1
}
key() { xdotool key --delay 40 "$@"; }
result() { "$layout_tool" "$work/results.json" get "$1"; }
# near VALUE EXPECTED TOLERANCE
near() { awk -v v="$1" -v e="$2" -v t="$3" 'BEGIN { d = v - e; if (d < 0) d = -d; exit !(d <= t) }'; }
expect_near() {
  local v
  v=$(result "$1") || fail "no $1 in the results"
  near "$v" "$2" "$3" || fail "$1 is $v, expected $2 ± $3"
  echo "ok: $1 = $v (expected $2 ± $3)"
}
expect_eq() {
  local v
  v=$(result "$1") || fail "no $1 in the results"
  [ "$v" = "$2" ] || fail "$1 is '$v', expected '$2'"
  echo "ok: $1 = $v"
}

case "$mode" in
  rating)
    wait_for instructions
    click continue
    # Trial 0 with the mouse: a drag on the first scale, a click on the second, then Next.
    wait_for rating 0
    click next                 # disabled until both scales are touched: must do nothing
    drag scale:glossy 0.2 0.7
    click scale:hazy 0.5
    # A drag the window reads late, as after a slow frame: the window is stopped while the
    # hand drags the second scale and moves on over the first. The press and the release must
    # count where they happened, not where the pointer is once the window reads them.
    kill -STOP "$app_pid"
    drag scale:hazy 0.1 0.3
    read -r x y < <(point scale:glossy 0.95 0.5)
    xdotool mousemove "$x" "$y" sleep 0.1
    kill -CONT "$app_pid"
    sleep 0.3
    click next
    # Trial 1 from the keyboard alone: Enter first (not answered yet), arrows, Tab, Enter.
    wait_for rating 1
    key Return
    key Right Right Right      # glossy: starts at 0.5, three steps of 0.01
    key Tab
    key shift+Left             # hazy: 0.5 - 0.1
    key Return
    wait_for end
    key space
    ;;
  2afc)
    wait_for instructions
    key Return
    # Side by side: Escape, then No, then the answer "j" (the wrong one: feedback follows).
    wait_for 2afc 0
    key Escape
    wait_for confirm-escape
    key n
    wait_for 2afc 0
    key j
    # In sequence: answer "f" once both intervals were shown.
    wait_for 2afc 1 response
    key f
    wait_for end
    key Return
    ;;
  *) fail "unknown mode $mode" ;;
esac

for _ in $(seq 200); do kill -0 "$app_pid" 2>/dev/null || break; sleep 0.05; done
wait "$app_pid" || fail "the session exited with $?"
app_pid=""

expect_eq /aborted false
case "$mode" in
  rating)
    expect_eq /trials/0/ratings/0/scale glossy
    expect_near /trials/0/ratings/0/value 0.7 0.01
    expect_eq /trials/0/ratings/0/changes 1
    expect_near /trials/0/ratings/1/value 0.3 0.01
    expect_eq /trials/0/ratings/1/changes 2
    expect_near /trials/1/ratings/0/value 0.53 0.0001
    expect_eq /trials/1/ratings/0/changes 3
    expect_near /trials/1/ratings/1/value 0.4 0.0001
    ;;
  2afc)
    expect_eq /trials/0/choice/position 1
    expect_eq /trials/0/choice/key j
    expect_eq /trials/0/events/0 escape-cancelled
    expect_eq /trials/1/choice/position 0
    expect_eq /trials/1/choice/key f
    ;;
esac
for t in 0 1; do
  echo "trial $t: $(result /trials/$t/flips) flips, $(result /trials/$t/dropped) dropped at $(result /trials/$t/refresh_hz) Hz, rt $(result /trials/$t/rt_ms) ms"
done
echo "PASS: $mode session in the real window"

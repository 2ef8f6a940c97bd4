#!/usr/bin/env bash
# End-to-end UI test: `apparatus run --windowed` in a real window on a private Xvfb server,
# driven with xdotool, then the study database is read with sqlite3.
#
#   display_run_test.sh rating|2afc APPARATUS FIXTURE LAYOUT_TOOL
# rating: a drag, a click and the keyboard fill two scales on two trials; the stored values
#         must be the ones set.
# 2afc:   F on the first trial, then Escape and Y: the session must be stored as aborted with
#         the first answer kept; running the same command again resumes at the second trial,
#         which J answers, and the session ends completed; `apparatus analyze` then reports two
#         runs, the Escape, the measured refresh and the display in sessions.csv.
set -euo pipefail

mode=$1
apparatus=$2
fixture=$3
layout_tool=$4

work=$(mktemp -d "${TMPDIR:-/tmp}/apparatus-run-ui.XXXXXX")
xvfb_pid=""
app_pid=""
cleanup() {
  local rc=$?
  [ -n "$app_pid" ] && kill "$app_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && wait "$xvfb_pid" 2>/dev/null || true
  if [ $rc -ne 0 ]; then
    echo "--- apparatus output"; cat "$work"/run*.log 2>/dev/null || true
    echo "--- last layout"; cat "$work/layout.json" 2>/dev/null || true
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$fixture" "$work" "$mode" || fail "could not write the protocol and stimulus set"

Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
for _ in $(seq 100); do [ -s "$work/display" ] && break; sleep 0.05; done
[ -s "$work/display" ] || fail "Xvfb did not start: $(cat "$work/xvfb.log")"
export DISPLAY=":$(head -n1 "$work/display")"
export APPARATUS_UI_LAYOUT="$work/layout.json"
db="$work/study.sqlite"

start_session() {  # $1: log name
  rm -f "$APPARATUS_UI_LAYOUT"
  "$apparatus" run "$work/protocol.yaml" --stimuli "$work/set" --db "$db" --participant P01 --windowed \
    --log-commits >"$work/$1.log" 2>&1 &
  app_pid=$!
}
end_session() {  # $1: expected exit status
  local rc=0
  for _ in $(seq 300); do kill -0 "$app_pid" 2>/dev/null || break; sleep 0.05; done
  wait "$app_pid" || rc=$?
  app_pid=""
  [ "$rc" = "$1" ] || fail "apparatus run exited with $rc, expected $1"
}
ui() { "$layout_tool" "$APPARATUS_UI_LAYOUT" "$@"; }
wait_for() { ui wait "$@" || fail "waiting for screen $*"; }
screen_now() { "$layout_tool" "$APPARATUS_UI_LAYOUT" get /screen 2>/dev/null || true; }
click() {
  local x y
  read -r x y < <(ui point "$1" "${2:-0.5}" "${3:-0.5}")
  xdotool mousemove "$x" "$y" sleep 0.05 click 1
}
drag() {
  local x0 y x1 _ i
  read -r x0 y < <(ui point "$1" "$2" 0.5)
  read -r x1 _ < <(ui point "$1" "$3" 0.5)
  xdotool mousemove "$x0" "$y" sleep 0.05 mousedown 1
  for i in 1 2 3 4 5; do xdotool mousemove $((x0 + (x1 - x0) * i / 5)) "$y" sleep 0.03; done
  xdotool mouseup 1
}
key() { xdotool key --delay 40 "$@"; }
sql() { sqlite3 -batch -noheader "$db" "$1"; }
expect_sql() {  # query, expected output
  local got
  got=$(sql "$1") || fail "query failed: $1"
  [ "$got" = "$2" ] || fail "$1 gave '$got', expected '$2'"
  echo "ok: $1 -> $(echo "$got" | tr '\n' ' ')"
}
# Leaves the instructions screen if it comes (a resumed session may show it again).
past_instructions() {
  local s=""
  for _ in $(seq 400); do
    s=$(screen_now)
    [ "$s" = "instructions" ] && { wait_for instructions; key space; return; }
    [ "$s" = "$1" ] && return
    sleep 0.05
  done
  fail "neither the instructions nor the $1 screen came (last: $s)"
}

case "$mode" in
  rating)
    start_session run
    past_instructions rating
    wait_for rating 0
    drag scale:glossy 0.2 0.8
    click scale:hazy 0.4
    sleep 0.2
    click next
    wait_for rating 1
    key Right Right        # glossy 0.52
    key Tab
    key Left               # hazy 0.49
    key space              # the protocol's next key
    wait_for end
    key space
    end_session 0
    expect_sql "SELECT status FROM sessions" "completed"
    expect_sql "SELECT trial_idx || ' ' || scale || ' ' || printf('%.2f', value) || ' ' || changes FROM responses ORDER BY trial_idx, scale" \
"0 glossy 0.80 1
0 hazy 0.40 1
1 glossy 0.52 2
1 hazy 0.49 1"
    # The session records its screen and how it was timed (Xvfb: no vertical blank).
    expect_sql "SELECT count(*) FROM events WHERE kind = 'display' AND detail LIKE 'window %flips paced by a timer%keys and buttons stamped with the X server''s times of them (within %ms); other input stamped as it arrives; OpenGL%'" "1"
    # The run says at its end whether the stimuli were shown as intended (on a loaded machine
    # the timer may drop one, so either line will do).
    grep -Eq "^P01: (no frame dropped in this run \([1-9][0-9]* stimulus frames shown\)|[0-9]+ frames? dropped in [0-9]+ of this run's 2 trials)" "$work/run.log" ||
      fail "no line on dropped frames in: $(cat "$work/run.log")"
    echo "ok: $(grep -E '^P01: .*dropped' "$work/run.log")"
    ;;
  2afc)
    start_session run1
    past_instructions 2afc
    wait_for 2afc 0
    key f
    wait_for 2afc 1
    key Escape
    wait_for confirm-escape
    key y
    end_session 0
    expect_sql "SELECT status FROM sessions" "aborted"
    expect_sql "SELECT trial_idx || ' ' || choice_position || ' ' || choice_key FROM responses ORDER BY trial_idx" "0 0 f"
    expect_sql "SELECT count(*) FROM events WHERE kind = 'escape-confirmed'" "1"
    # The same command resumes the session at trial 1.
    start_session run2
    past_instructions 2afc
    wait_for 2afc 1
    key j
    wait_for end
    key space
    end_session 0
    expect_sql "SELECT status FROM sessions" "completed"
    expect_sql "SELECT count(*) FROM sessions" "1"
    expect_sql "SELECT trial_idx || ' ' || choice_position || ' ' || choice_key FROM responses ORDER BY trial_idx" \
"0 0 f
1 1 j"
    # Recorded again when the session resumed.
    expect_sql "SELECT count(*) FROM events WHERE kind = 'display'" "2"
    # The analysis reads back how the session ran: two runs, one Escape, flips measured on a
    # window, and the display as recorded at the resume.
    "$apparatus" analyze "$db" -o "$work/report" --no-figures --bootstrap 20 >"$work/analyze.log" 2>&1 ||
      fail "apparatus analyze failed: $(cat "$work/analyze.log")"
    grep -q "^  sessions: 1, 2 trials answered; trials with dropped frames: " "$work/analyze.log" ||
      fail "no sessions line in: $(cat "$work/analyze.log")"
    csv_sql() { sqlite3 -batch -noheader :memory: ".import --csv $work/report/sessions.csv s" "$1"; }
    got=$(csv_sql "SELECT participant || ' ' || status || ' ' || trials_done || ' ' || runs || ' ' || escapes FROM s")
    [ "$got" = "P01 completed 2 2 1" ] || fail "sessions.csv: $got, expected 'P01 completed 2 2 1'"
    got=$(csv_sql "SELECT CAST(refresh_hz AS REAL) > 0 AND CAST(flips AS INTEGER) > 0 AND display LIKE 'window %OpenGL%' FROM s")
    [ "$got" = "1" ] || fail "sessions.csv has no measured refresh, flips or display: $(cat "$work/report/sessions.csv")"
    echo "ok: sessions.csv: $(csv_sql "SELECT 'refresh ' || refresh_hz || ' Hz, ' || flips || ' flips, ' || dropped_frames || ' dropped' FROM s")"
    ;;
  *) fail "unknown mode $mode" ;;
esac
expect_sql "PRAGMA integrity_check" "ok"
echo "flips per trial: $(sql "SELECT group_concat(n) FROM (SELECT count(*) AS n FROM flips GROUP BY trial_idx ORDER BY trial_idx)")"
echo "PASS: apparatus run --windowed, $mode"

#!/usr/bin/env bash
# The onboard runtime's stop and restart guarantees, on a short simulated drive
# (tests/firmware_demo/short_sim.yaml, 420 frames, checkpoints every 0.3 s, a loop budget that binds):
#   sigterm  SIGTERM mid-run: exit 0, a complete report.json with "stopped_by_signal": true
#   resume   kill -9 at random points, then --resume: the run continues from the last
#            checkpoint (resumed_from_frame > 0, frame numbering continues to the end of the
#            drive) and keeps every loop verified before it
# Usage: check_runtime.sh DEMO OUT_DIR [sigterm|resume|all]
set -uo pipefail
demo=$1
out=$2
what=${3:-all}
config="$(dirname "$0")/short_sim.yaml"
frames_total=420
mkdir -p "$out"
fail() { echo "check_runtime: FAIL: $*" >&2; exit 1; }
key() { grep -o "\"$2\": [^,}]*" "$1/report.json" | head -1 | sed 's/.*: //'; }

# Waits until the run has processed at least $2 frames (its frames.csv): returns 0; 1 when the
# run ended before (its log is printed), 2 after 600 s (the sanitizer build on a loaded 2-core
# machine is slow: a count of polls is not a time limit).
wait_frames() {
  local dir=$1 want=$2 pid=$3 log=$4
  local deadline=$((SECONDS + 600))
  while [ $SECONDS -lt $deadline ]; do
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "check_runtime: the run ended; its log:" >&2
      tail -20 "$log" >&2
      return 1
    fi
    local lines=0
    [ -f "$dir/frames.csv" ] && lines=$(($(wc -l < "$dir/frames.csv") - 1))
    [ "$lines" -ge "$want" ] && return 0
    sleep 0.1
  done
  echo "check_runtime: $want frames not reached in 600 s (at $lines)" >&2
  return 2
}

if [ "$what" = sigterm ] || [ "$what" = all ]; then
  dir="$out/sigterm"
  rm -rf "$dir"
  "$demo" --source sim --config "$config" --out "$dir" --quiet > "$out/sigterm.log" 2>&1 &
  pid=$!
  wait_frames "$dir" 60 $pid "$out/sigterm.log" || fail "60 frames not reached"
  kill -TERM $pid
  wait $pid
  rc=$?
  [ $rc -eq 0 ] || fail "SIGTERM: exit code $rc"
  [ -f "$dir/report.json" ] || fail "SIGTERM: no report.json"
  python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$dir/report.json" 2>/dev/null ||
    grep -q '"wall_s"' "$dir/report.json" || fail "SIGTERM: report.json incomplete"
  [ "$(key "$dir" stopped_by_signal)" = true ] || fail "SIGTERM: stopped_by_signal is not true"
  processed=$(key "$dir" frames)
  [ "$processed" -ge 60 ] && [ "$processed" -lt $frames_total ] ||
    fail "SIGTERM: $processed frames processed"
  for f in trajectory_kitti.txt map.g2o loops.csv checkpoint.lcv poses.csv manifest.json; do
    [ -s "$dir/$f" ] || fail "SIGTERM: $f missing"
  done
  echo "check_runtime: sigterm ok ($processed frames, stopped_by_signal true)"
fi

if [ "$what" = resume ] || [ "$what" = all ]; then
  for attempt in 1 2 3; do
    dir="$out/resume$attempt"
    rm -rf "$dir"
    # Kill somewhere after the first revisits (frame ~240) have used the loop budget, before the
    # end.
    kill_at=$((290 + RANDOM % 80))
    "$demo" --source sim --config "$config" --out "$dir" --quiet > "$out/resume$attempt-a.log" 2>&1 &
    pid=$!
    wait_frames "$dir" $kill_at $pid "$out/resume$attempt-a.log" ||
      fail "attempt $attempt: frame $kill_at not reached"
    kill -9 $pid
    wait $pid 2>/dev/null
    [ -f "$dir/checkpoint.lcv" ] || fail "attempt $attempt: no checkpoint after kill -9 at ~$kill_at"
    "$demo" --source sim --config "$config" --out "$dir" --resume "$dir" \
      > "$out/resume$attempt-b.log" 2>&1
    rc=$?
    [ $rc -eq 0 ] || { cat "$out/resume$attempt-b.log"; fail "attempt $attempt: resume exit $rc"; }
    line=$(grep -o 'resumed from [^:]*: [0-9]* frames, [0-9]* loops' "$out/resume$attempt-b.log")
    [ -n "$line" ] || fail "attempt $attempt: the resumed run did not say what it resumed"
    first_frames=$(echo "$line" | sed 's/.*: \([0-9]*\) frames.*/\1/')
    first_loops=$(echo "$line" | sed 's/.* \([0-9]*\) loops/\1/')
    resumed_from=$(key "$dir" resumed_from_frame)
    [ "$resumed_from" -gt 0 ] || fail "attempt $attempt: resumed_from_frame $resumed_from"
    [ "$resumed_from" -eq "$first_frames" ] || fail "attempt $attempt: resumed_from_frame mismatch"
    [ "$(key "$dir" frames)" -eq $frames_total ] ||
      fail "attempt $attempt: $(key "$dir" frames) frames in the end, expected $frames_total"
    loops=$(key "$dir" loops_verified)
    [ "$loops" -ge "$first_loops" ] ||
      fail "attempt $attempt: loops_verified $loops < the $first_loops before the checkpoint"
    logged=$(($(wc -l < "$dir/loops.csv") - 1))
    [ "$logged" -ge "$first_loops" ] || fail "attempt $attempt: loops.csv has $logged loops"
    poses=$(wc -l < "$dir/trajectory_kitti.txt")
    [ "$poses" -eq $frames_total ] || fail "attempt $attempt: trajectory has $poses poses"
    # The loop budget across the checkpoint. Its bucket holds at most 10 loops and gains
    # (3000 - 10) / 100 000 a frame, so from the frame t0 of the first loop that entered the map
    # to the end it allows 10 + 0.03 (420 - t0) loops, and the drive wants more: the count of
    # loops kept out is restored from the checkpoint. (The resumed part, its database empty,
    # closes few loops, so the bucket's replay itself is tested by
    # LoopBudget.AReplayEndsWhereTheLiveRunWas.)
    to_map=$(key "$dir" loops_to_map)
    kept_out=$(key "$dir" loops_kept_out_by_budget)
    t0=$(awk -F, 'NR > 1 && $9 == 1 && (m == "" || $4 < m) { m = $4 } END { print m }' \
      "$dir/loops.csv")
    [ -n "$t0" ] || fail "attempt $attempt: no loop entered the map"
    budget=$((10 + (3000 - 10) * (frames_total - t0) / 100000))
    [ "$to_map" -le "$budget" ] ||
      fail "attempt $attempt: $to_map loops entered the map from frame $t0, the budget allows $budget"
    [ "$kept_out" -gt 0 ] || fail "attempt $attempt: the loop budget kept no loop out"
    echo "check_runtime: resume $attempt ok (killed at ~$kill_at, resumed from $resumed_from" \
      "with $first_loops loops; $loops loops in the end; $to_map in the map, budget $budget)"
  done
fi

#!/usr/bin/env bash
# The soak (docs/reliability.md, "Soak"; ctest label `soak`, outside the default test command):
# FRAMES frames of the simulated campus (tests/firmware_demo/soak_sim.yaml: the demo's route grid
# and capacities at 320x240) through lcv_firmware_demo in its deterministic mode, with
#   - resident memory sampled from /proc/PID/status every 2 s into OUT/rss.csv
#     (seconds, VmRSS kB, frames logged so far), and required flat after the warm-up: the last
#     sample taken while frames were being processed (not the shutdown's: the final solve, the
#     evaluation and the outputs come after the last frame, and are reported) exceeds the first sample at or after WARMUP_FRAMES frames by at most
#     RSS_TOLERANCE_KB (default: 1 % of the peak, about 3.7 MB; a leak of 100 bytes a frame over
#     the 35 000 frames after the warm-up is 3.5 MB). WARMUP_FRAMES (default 65000): every
#     capacity of soak_sim.yaml has filled by then — the sampler's 60 000-frame trajectory and
#     2.5 M-constraint rings (50 000 frames of N_t = 50), the 6000-node map (60 000 frames at
#     W = 10): before it the map, and the map thread's solver workspace with it, still grow;
#   - every counter consistent in report.json: frames == FRAMES, the camera's frames == processed +
#     corrupt + dropped, one frame-log and one pose-log record per frame, one verification-log
#     record per verification (a record the writer dropped is counted, and counts here);
#   - exit 0 and a complete output set (manifest.json).
# Under a sanitizer (SANITIZED=1) the memory criterion is not applied (ASan's quarantine and
# shadow grow by design); its own reports fail the run (halt_on_error).
# Usage: check_soak.sh DEMO OUT_DIR FRAMES [SANITIZED]
set -uo pipefail
demo=$1
out=$2
frames=$3
sanitized=${4:-0}
here="$(cd "$(dirname "$0")" && pwd)"
fail() { echo "check_soak: FAIL: $*" >&2; exit 1; }
# key FILE NAME: the first numeric or boolean value of "NAME" in FILE.
key() { grep -o "\"$2\": [^,}]*" "$1" | head -1 | sed 's/.*: //'; }
# nested FILE OBJECT NAME: "NAME" inside the object "OBJECT" (one level, no nested objects before).
nested() { grep -o "\"$2\": {[^}]*}" "$1" | head -1 | grep -o "\"$3\": [^,}]*" | sed 's/.*: //'; }

rm -rf "$out"
mkdir -p "$out"
sed "s/^  frames: 100000$/  frames: $frames/" "$here/soak_sim.yaml" > "$out/soak.yaml"
grep -q "^  frames: $frames$" "$out/soak.yaml" || fail "could not set the frame count in soak.yaml"
run="$out/run"
start=$SECONDS
"$demo" --source sim --config "$out/soak.yaml" --out "$run" --quiet > "$out/demo.log" 2>&1 &
pid=$!
echo "seconds,rss_kb,frames_logged" > "$out/rss.csv"
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null)
  logged=0
  [ -f "$run/frames.csv" ] && logged=$(($(wc -l < "$run/frames.csv") - 1))
  [ -n "$rss" ] && echo "$((SECONDS - start)),$rss,$logged" >> "$out/rss.csv"
  sleep 2
done
wait "$pid"
rc=$?
elapsed=$((SECONDS - start))
[ "$rc" -eq 0 ] || { tail -20 "$out/demo.log" >&2; fail "the demo exited $rc"; }
report="$run/report.json"
[ -f "$report" ] || fail "no report.json"
[ -f "$run/manifest.json" ] || fail "no manifest.json (output set incomplete)"

processed=$(key "$report" frames_processed_this_run)
corrupt=$(key "$report" corrupt_frames)
dropped=$(key "$report" frames_dropped_capture)
camera_frames=$(nested "$report" camera frames)
verifications=$(key "$report" verifications)
frame_records=$(($(nested "$report" frames records) + $(nested "$report" frames dropped)))
pose_records=$(($(nested "$report" poses records) + $(nested "$report" poses dropped)))
verification_records=$(($(nested "$report" verifications records) + \
                        $(nested "$report" verifications dropped)))
echo "check_soak: $processed frames in ${elapsed} s; camera $camera_frames, corrupt $corrupt," \
     "dropped $dropped; logs: frames $frame_records, poses $pose_records," \
     "verifications $verification_records of $verifications"
[ "$processed" = "$frames" ] || fail "processed $processed frames, want $frames"
[ "$camera_frames" -eq $((processed + corrupt + dropped)) ] ||
  fail "camera frames $camera_frames != processed $processed + corrupt $corrupt + dropped $dropped"
[ "$frame_records" -eq "$processed" ] || fail "frame log: $frame_records records for $processed frames"
[ "$pose_records" -eq "$processed" ] || fail "pose log: $pose_records records for $processed frames"
[ "$verification_records" -eq "$verifications" ] ||
  fail "verification log: $verification_records records for $verifications verifications"

samples=$(($(wc -l < "$out/rss.csv") - 1))
warmup=${WARMUP_FRAMES:-65000}
after_setup=$(nested "$report" rss_kb after_setup)
peak=$(awk -F, 'NR > 1 && $2 > m {m = $2} END {print m}' "$out/rss.csv")
# The criterion is the per-frame path's: the last sample taken while frames were still being
# processed. After the last frame the demo runs the final map solve, the end-of-run evaluation and
# writes its outputs; that sample (end) is reported, not judged.
last=$(awk -F, -v n="$frames" 'NR > 1 && $3 < n {v = $2} END {print v}' "$out/rss.csv")
end=$(awk -F, 'END {print $2}' "$out/rss.csv")
# RSS every 10 000 frames, for the log.
awk -F, 'NR > 1 && $3 >= next_at {printf "check_soak:   frame %6d: RSS %d kB\n", $3, $2; next_at += 10000}' \
  next_at=0 "$out/rss.csv"
reference=$(awk -F, -v w="$warmup" 'NR > 1 && $3 >= w {print $2; exit}' "$out/rss.csv")
if [ "$sanitized" = 1 ] || [ -z "$reference" ]; then
  echo "check_soak: RSS kB after setup $after_setup, last $last, end $end, peak $peak ($samples samples);" \
       "memory criterion not applied (sanitizer build, or fewer than $warmup frames)"
  exit 0
fi
[ -n "$last" ] || fail "no RSS sample was taken while frames were processed"
tolerance=${RSS_TOLERANCE_KB:-$((peak / 100))}
echo "check_soak: RSS kB after setup $after_setup, at frame $warmup $reference, last while" \
     "processing $last, at the end (final solve, evaluation, outputs) $end, peak $peak" \
     "($samples samples; tolerance $tolerance)"
[ $((last - reference)) -le "$tolerance" ] ||
  fail "resident memory grew by $((last - reference)) kB after the warm-up ($warmup frames)"
echo "check_soak: PASS"

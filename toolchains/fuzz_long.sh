#!/usr/bin/env bash
# The long fuzzing run of docs/reliability.md ("Fuzzing"): each harness of the fuzz preset until
# it has used at least CPU_SECONDS of CPU (default 600: the issue's 10 CPU-minutes), measured
# with /usr/bin/time-like accounting of the fuzzer process (user + system), in sessions of
# SESSION_SECONDS wall time (default 300) on the harness's growing corpus, random seeds. On a
# shared machine a session gets less than its wall time in CPU: the sessions go on until the CPU
# total is reached. Stops at the first finding (the fuzzer's exit code is not 0) and leaves the
# reproducer in <build>/fuzz/artifacts/<harness>/.
# Usage: toolchains/fuzz_long.sh [BUILD_DIR] [HARNESS ...]   (default build/fuzz, every harness)
# Output: one line per session on stderr, and per harness a summary line on stdout:
#   <harness> cpu_s=<n> sessions=<n> runs=<n> cov=<n> ft=<n> corpus=<n> findings=<n>
set -uo pipefail
build=${1:-build/fuzz}
shift || true
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(calibration config g2o pgm replay_layouts stereo_decoder vocabulary writers)
fi
cpu_target=${CPU_SECONDS:-600}
session=${SESSION_SECONDS:-300}
source_dir="$(cd "$(dirname "$0")/.." && pwd)"
root="$build/fuzz"
clock_ticks=$(getconf CLK_TCK)
status=0
for harness in "${harnesses[@]}"; do
  fuzzer="$build/bin/lcv_fuzz_$harness"
  [ -x "$fuzzer" ] || { echo "fuzz_long: $fuzzer not built (cmake --preset fuzz)" >&2; exit 2; }
  mkdir -p "$root/corpus/$harness" "$root/artifacts/$harness"
  cpu=0 sessions=0 runs=0 findings=0 cov=0 ft=0
  log="$root/long_$harness.log"
  : > "$log"
  while [ "$cpu" -lt "$cpu_target" ]; do
    # CPU time of the fuzzer from /proc/self/stat of a wrapper shell: utime + stime of the
    # waited-for children (fields 16 and 17, cutime and cstime), in clock ticks.
    bash -c 'cd "$1" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
               "$2" -max_total_time="$3" -seed=0 -timeout=5 -rss_limit_mb=2048 -max_len=65536 \
               -print_final_stats=1 -artifact_prefix="$4/" "$5" "$6" "$7" "$8" >> "$9" 2>&1
             rc=$?
             read -r -a stat < /proc/$$/stat
             echo "$rc $((stat[15] + stat[16]))"' _ \
      "$root" "$(realpath "$fuzzer")" "$session" "$(realpath "$root/artifacts/$harness")" \
      "$(realpath "$root/corpus/$harness")" "$(realpath "$root/seeds/$harness")" \
      "$source_dir/tests/fuzz/seeds/$harness" "$source_dir/tests/fuzz/regression/$harness" \
      "$(realpath "$log")" > "$root/long_$harness.result"
    read -r rc ticks < "$root/long_$harness.result"
    cpu=$((cpu + ticks / clock_ticks))
    sessions=$((sessions + 1))
    session_runs=$(grep -o "stat::number_of_executed_units: [0-9]*" "$log" | tail -1 | awk '{print $2}')
    runs=$((runs + ${session_runs:-0}))
    last=$(grep -E "^#[0-9]+.*(DONE|pulse|NEW|REDUCE)" "$log" | tail -1)
    cov=$(echo "$last" | grep -o "cov: [0-9]*" | awk '{print $2}')
    ft=$(echo "$last" | grep -o "ft: [0-9]*" | awk '{print $2}')
    echo "fuzz_long: $harness session $sessions: rc $rc, cpu total ${cpu} s, $last" >&2
    if [ "$rc" -ne 0 ]; then
      findings=1
      status=1
      echo "fuzz_long: $harness: FINDING (exit $rc), see $log and $root/artifacts/$harness/" >&2
      break
    fi
  done
  corpus=$(find "$root/corpus/$harness" -type f | wc -l)
  echo "$harness cpu_s=$cpu sessions=$sessions runs=$runs cov=${cov:-0} ft=${ft:-0} corpus=$corpus findings=$findings"
done
exit $status

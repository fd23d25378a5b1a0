#!/usr/bin/env bash
# Regenerates the golden files of the cross-target determinism tests (docs/determinism.md) from the
# host build. Run only after an intended change of decisions, then check that the aarch64 build
# (under qemu) still matches: ctest --test-dir build/aarch64 -L 'golden' --output-on-failure.
# tests/golden/lcv_eval_kitti00_s7_former.txt (the simulator with its realism switches off) is
# never regenerated: it was recorded before the switches existed.
#   toolchains/regenerate_golden.sh [eval] [pipeline]     (default: eval)
set -euo pipefail
cd "$(dirname "$0")/.."
data=${LCV_DATA_DIR:-../shared/data}
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(eval)
for target in "${targets[@]}"; do
  case "$target" in
    eval)
      cmake --build build/host --target lcv_eval
      digest=$(mktemp)
      build/host/bin/lcv_eval --trajectory "$data/trajectories/KITTI_00_gt.txt" --frames 1600 \
        --setting 7 --seed 1 --map-solves 2 --quiet --digest "$digest"
      {
        echo "# lcv_eval decision digest: KITTI 00 ground truth, first 1600 frames, setting 7, seed 1, --map-solves 2"
        echo "# (tests/evaluation/CMakeLists.txt: lcv_eval_golden_kitti00). The same file for host, asan and aarch64."
        echo "# Regenerate (only after an intended change of decisions): toolchains/regenerate_golden.sh"
        cat "$digest"
      } > tests/golden/lcv_eval_kitti00_s7.txt
      rm -f "$digest"
      echo "wrote tests/golden/lcv_eval_kitti00_s7.txt"
      ;;
    pipeline)
      cmake --build build/host --target lcv_test_golden_pipeline
      LCV_WRITE_GOLDEN=1 build/host/bin/lcv_test_golden_pipeline
      echo "wrote tests/golden/pipeline_campus300.txt"
      ;;
    *)
      echo "usage: $0 [eval] [pipeline]" >&2
      exit 2
      ;;
  esac
done

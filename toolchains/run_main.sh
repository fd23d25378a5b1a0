#!/usr/bin/env bash
# The main job, as the README's first command gives it: installs the host dependencies, builds the
# host preset (Release) and runs the most complete end-to-end program the project has so far:
# lcv_eval — the guided-sampling engine verifying K = 5 pairs per frame on the built-in campus
# route (6000 frames, constraint-level simulator), with hypotheses solved on the pose-graph solver
# and the verified loops in the main map. Prints the summary; writes the JSON report and the plots
# (precision-recall, trajectory, the paper's figures) into build/main/.
# (When the firmware demo exists, this becomes the demo on the simulated campus.)
set -euo pipefail
cd "$(dirname "$0")/.."

toolchains/install_deps.sh
cmake --preset host
cmake --build --preset host
mkdir -p build/main
build/host/bin/lcv_eval --frames 6000 --pairs-per-frame 5 --setting 11 --seed 1 \
  --report build/main/report.json --out build/main
echo "run_main: report in build/main/report.json, plots and CSV in build/main/"

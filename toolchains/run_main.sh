#!/usr/bin/env bash
# The main job, as the README's first command gives it: installs the host dependencies, builds the
# host preset (Release) and runs the onboard application on the simulated campus —
# lcv_firmware_demo --source sim: 3000 stereo frames (640x480, Bumblebee2 raw format, 1200 m with
# several loops and look-alike facades) through decode, stereo odometry, place recognition, guided
# sampling with K = 5 real verifications per frame, hypotheses and the main map, against a 10 Hz
# deadline. Prints the per-stage timing table and the loop/ATE figures; writes trajectories
# (KITTI, TUM), the map (g2o), loops (CSV), plots (SVG) and report.json into build/demo/.
# The constraint-level evaluation of the paper's strategies is toolchains/run_results.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

toolchains/install_deps.sh
cmake --preset host
cmake --build --preset host --target lcv_firmware_demo
build/host/bin/lcv_firmware_demo --source sim --config firmware_demo/config/campus.yaml \
  --out build/demo
echo "run_main: report in build/demo/report.json; trajectories, map.g2o, loops.csv and plots in build/demo/"

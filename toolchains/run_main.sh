#!/usr/bin/env bash
# The main job, as the README's first command gives it: installs the host dependencies, builds the
# host preset (Release) and runs the most complete end-to-end program the project has so far.
#
# Today that is the installed-package consumer (tests/consumer): the library built, installed and
# used through find_package(lcv). As the pipeline grows this becomes the pose-graph tool on a real
# dataset, then lcv_eval, then the firmware demo on the simulated campus.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

toolchains/install_deps.sh
cmake --preset host
cmake --build --preset host
cmake --install build/host --prefix build/host-install >/dev/null
cmake -S tests/consumer -B build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$root/build/host-install" >/dev/null
cmake --build build/consumer >/dev/null
build/consumer/lcv_consumer

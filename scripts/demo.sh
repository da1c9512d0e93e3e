#!/usr/bin/env bash
# The main job on its embedded default: set up, build, run the whole pipeline on a synthetic scene
# with an arm occluding half the rope; prints the tracker summary and the evaluation, and leaves
# overlay PNGs, the track and the ground truth in ./ropetrack-demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
build/release/tools/ropetrack demo --scene arm_over --out ropetrack-demo "$@"

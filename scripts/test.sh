#!/usr/bin/env bash
# Every test: set up the machine, build (Release preset), run the whole ctest suite.
#   scripts/test.sh           Release build and tests
#   scripts/test.sh --asan    the same under AddressSanitizer + UndefinedBehaviorSanitizer
set -euo pipefail
cd "$(dirname "$0")/.."
preset=release
[ "${1:-}" = "--asan" ] && preset=asan
bash scripts/setup.sh
cmake --preset "$preset"
cmake --build --preset "$preset" -j "$(nproc)"
ctest --preset "$preset" -j "$(nproc)"

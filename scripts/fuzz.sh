#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz for a fixed time each, from the seed corpus kept in the
# repo (copied to a scratch folder: the repo's corpus never grows), with fixed seeds.
#
# Usage: scripts/fuzz.sh [--seconds N] [--seed S] [target...]
#   targets: lcm_frame lcmlog tum point_file text_track gripper_file config tracker (default: all), N default 20, S default 1
#   (CI uses seed 1; other seeds explore other mutation paths).
# Prints one line per target: "fuzz <target>: <execs> execs in <N> s, <k> crashes", and exits
# non-zero if any target crashed (the input is kept in build/fuzz/artifacts/<target>/, the log
# tail is printed). Configures and builds the preset `fuzz` (clang, ASan+UBSan) first.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
seconds=20
seed=1
targets=()
all=(lcm_frame lcmlog tum point_file text_track gripper_file config tracker)
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a value}; shift 2 ;;
    --seconds=*) seconds=${1#--seconds=}; shift ;;
    --seed) seed=${2:?--seed needs a value}; shift 2 ;;
    --seed=*) seed=${1#--seed=}; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [ -d "$root/tests/fuzz/corpus/$t" ] || { echo "fuzz.sh: unknown target $t (known: ${all[*]})" >&2; exit 2; }
done

cd "$root"
build=build/fuzz
cmake --preset fuzz >"${TMPDIR:-/tmp}/ropetrack-fuzz-configure.log" 2>&1 ||
  { cat "${TMPDIR:-/tmp}/ropetrack-fuzz-configure.log" >&2; exit 1; }
cmake --build "$build" -j2 --target "${targets[@]/%/_fuzz}" >"${TMPDIR:-/tmp}/ropetrack-fuzz-build.log" 2>&1 ||
  { tail -50 "${TMPDIR:-/tmp}/ropetrack-fuzz-build.log" >&2; exit 1; }

scratch=$(mktemp -d "${TMPDIR:-/tmp}/ropetrack-fuzz.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# One thread per library pool: the machine's cores are shared, and runs stay comparable.
export OPENCV_FOR_THREADS_NUM=1 OMP_NUM_THREADS=1
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

status=0
for t in "${targets[@]}"; do
  work="$scratch/$t"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp tests/fuzz/corpus/"$t"/* "$work/corpus/"
  if [ -d tests/fuzz/regressions/"$t" ]; then cp tests/fuzz/regressions/"$t"/* "$work/corpus/" 2>/dev/null || true; fi
  # The decoders must never allocate much more than the message or log they read.
  malloc_limit=2048
  case "$t" in lcm_frame|lcmlog) malloc_limit=64 ;; esac
  rc=0
  "$build/tests/fuzz/${t}_fuzz" -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb="$malloc_limit" -max_len=16384 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log" 2>&1 || rc=$?
  execs=$(awk '/stat::number_of_executed_units/ {print $2}' "$work/log" | tail -1)
  crashes=$(find "$work/artifacts" -type f | wc -l)
  [ "$rc" -eq 0 ] || [ "$crashes" -gt 0 ] || crashes=1  # died without leaving an input
  echo "fuzz $t: ${execs:-0} execs in $seconds s (seed $seed), $crashes crashes"
  if [ "$crashes" -gt 0 ]; then
    status=1
    mkdir -p "$build/artifacts/$t"
    cp "$work"/artifacts/* "$build/artifacts/$t/" 2>/dev/null || true
    echo "--- $t: last lines of the log (inputs in $build/artifacts/$t/) ---"
    grep -v '^#[0-9]' "$work/log" | tail -40
  fi
done
exit $status

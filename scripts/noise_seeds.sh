#!/bin/bash
# The phys_* scenes rendered with other depth/colour noise seeds than `ropetrack accuracy`'s
# (seed 1), tracked with the defaults and scored by `ropetrack eval` (docs/accuracy.md, "Other
# noise seeds"): how much the figures move with the noise alone.
# Usage: scripts/noise_seeds.sh [path/to/ropetrack] [seeds, default "2 3"]
set -euo pipefail
tool=${1:-build/release/tools/ropetrack}
seeds=${2:-2 3}
scenes="phys_drag_slow phys_drag_fast phys_pull_fast phys_lift_middle phys_fold_u phys_lift_away phys_push_distractor phys_drag_occluder"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "| scene | seed | mean mm | p95 mm | max mm | curve mm | flips |"
echo "|---|---:|---:|---:|---:|---:|---:|"
for scene in $scenes; do
  for seed in $seeds; do
    "$tool" synth "$scene" "$dir/$scene" --seed "$seed" --force > /dev/null
    "$tool" play --source "tum:$dir/$scene" --out-track "$dir/track.txt" --quiet > /dev/null
    "$tool" eval --truth "$dir/$scene/groundtruth.txt" --track "$dir/track.txt" |
      awk -v s="$scene" -v n="$seed" '/^node error  /{m=$6; p=$10; x=$12} /^curve error  /{c=$6} /^order flips/{f=$4}
        END{printf "| %s | %s | %s | %s | %s | %s | %s |\n", s, n, m, p, x, c, f}'
  done
done

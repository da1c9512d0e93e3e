#!/bin/bash
# The manipulation changes switched off one at a time on the phys_* scenes (docs/accuracy.md,
# "Manipulation"): one `ropetrack accuracy --full-only` per variant, rows renamed by variant.
# Usage: scripts/manipulation_ablation.sh [path/to/ropetrack]
set -euo pipefail
tool=${1:-build/release/tools/ropetrack}
scenes=phys_drag_slow,phys_drag_fast,phys_pull_fast,phys_lift_middle,phys_fold_u,phys_lift_away,phys_push_distractor,phys_drag_occluder
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
variants=(
  "defaults|"
  "no_end_anchor|tracking: {end_anchor: {enabled: false}}"
  "no_straighten_hidden|tracking: {end_anchor: {straighten_hidden: false}}"
  "spr_1e6|registration: {spr: {lambda: 1.0e6, tau: 1.0e6}}"
  "gate_8cm|tracking: {gate_distance: 0.08}"
  "no_hidden_node_mask|tracking: {experimental: {hidden_node_mask: false}}"
  "no_reinit_keeps_rope|tracking: {experimental: {reinit_keeps_rope: false}}"
  "reinit_height_5cm|tracking: {experimental: {reinit_max_height: 0.05}}"
  "no_sim_suspension|tracking: {sim_max_height: 0}"
  "no_hold_when_hidden|tracking: {end_anchor: {hold_when_hidden: false}}"
  "reinit_by_shape|tracking: {experimental: {reinit_match_ends: false}}"
)
echo "| scene | variant | frames | statuses (T/O/L) | mean mm | p95 mm | max mm | occl>30% mean mm | curve mm | flips | slip mm | LOST in view |"
echo "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|"
for v in "${variants[@]}"; do
  name=${v%%|*}
  printf '%s\n' "${v#*|}" > "$dir/$name.yaml"
  "$tool" accuracy --full-only --scenes "$scenes" --config "$dir/$name.yaml" | grep '^| phys' | sed "s/full (FL)/$name/"
done

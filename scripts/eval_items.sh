#!/usr/bin/env bash
# The paper's section V for every kitchen-item class where it belongs in our two dishwashers: runs
# apps/eval_placer on each scene of docs/scenes/ (one rack, one item) with the same protocol (COUNT examples
# drawn on the rack cloud's upper surface, 5 stratified 70/30 splits, logistic regression, linear and RBF
# SVMs, balanced class weights, grid search on balanced error) and writes one JSON and Markdown table per
# scene under docs/evaluation/items/, then the summary docs/evaluation/items_summary.{md,json}
# (scripts/eval_items_summary.py). An item with fewer than 4 valid examples at COUNT is listed as such.
# CANDIDATES=feasible passes --candidates feasible (only start poses that do not cut into the rack;
# training_data.h) and names the outputs *_COUNT_feasible and items_summary_COUNT_feasible.
#
#   scripts/eval_items.sh [BUILD_DIR] [COUNT] [CANDIDATES]      (defaults: build, 340, all)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
count=${2:-340}
candidates=${3:-all}
case "$candidates" in
  all) suffix="" ;;
  feasible) suffix="_feasible" ;;
  *) echo "eval_items.sh: CANDIDATES must be all or feasible, got '$candidates'" >&2; exit 2 ;;
esac
cd "$root"  # paths relative to the source tree, so that the outputs name no machine's directories
out=docs/evaluation/items
mkdir -p "$out"
scenes=(dw1_lower_dinner_plate dw1_lower_salad_plate dw1_lower_saucer dw2_lower_dinner_plate dw2_lower_salad_plate
        dw2_upper_cereal_bowl dw2_upper_soup_bowl dw2_upper_mug dw2_upper_wine_glass dw2_upper_tumbler)
for s in "${scenes[@]}"; do
  name=${s}_${count}${suffix}
  rm -f "$out/$name.json" "$out/$name.md" "$out/$name.log"
  echo "== $s ($count examples, candidates $candidates)"
  if ! "$build/apps/eval_placer" --scene "docs/scenes/$s.scene" --count "$count" --threads 2 \
       --placing-points upper --candidates "$candidates" --title "$s" --json "$out/$name.json" --md "$out/$name.md" > "$out/$name.log" 2>&1; then
    tail -1 "$out/$name.log"
  fi
done
python3 scripts/eval_items_summary.py "$out" "$count" --suffix "$suffix" "${scenes[@]}"

#!/usr/bin/env bash
# The main job on the sample data ($VKLABEL_DATA, default ../shared/data): a real RGB-D log to a
# labelled dataset with no hand edits, the flow of the README's "typical scene" block. Fuse the
# 7-Scenes kitchen, mesh it, cut the mug on the table out of the mesh into an object library,
# align the table and the mug from pixels of frame 0, render LabelFusion, BOP and COCO labels,
# and check that every aligned object is labelled. Outputs land in build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${VKLABEL_DATA:-../shared/data}"
LOG="$DATA/7scenes-redkitchen-seq01"
VK=build/bin/vklabel
OUT=build/demo
SCENE="$OUT/kitchen"
fail() { echo "demo FAILED: $*" >&2; exit 1; }
trap 'fail "line $LINENO: $BASH_COMMAND (exit status $?)"' ERR
[[ -d "$LOG" ]] || fail "no 7-Scenes log at $LOG (set VKLABEL_DATA to the folder holding 7scenes-redkitchen-seq01)"
rm -rf "$OUT"  # the library must not hold a mug from an earlier run
mkdir -p "$OUT"
start=$SECONDS

$VK info "$LOG"
$VK fuse "$LOG" -o "$SCENE" --frames 60 --quiet                  # frames 0-59 (2 s): the table and a mug
$VK mesh "$SCENE" --max-depth 2 --quiet                           # TSDF scene mesh of what is nearer than 2 m
$VK align "$SCENE" table --frame 0 --pixel 440,215                # pixels are of the depth image
mug=$($VK align "$SCENE" pick --frame 0 --pixel 398,180)
$VK mesh "$SCENE" --object mug --radius 0.08 --library "$OUT/objects" --click "$mug"
$VK align "$SCENE" 1click --object mug --frame 0 --pixel 398,180 --min-confidence 10
$VK render "$SCENE" --format labelfusion,bop,coco
$VK stats "$SCENE/labels/bop" --montage "$OUT/montage.png"

# Every aligned object must be visible in some frame's labels.
placed=$($VK align "$SCENE" list | awk 'NR > 1 && $1 ~ /^[0-9]+$/ {print $2}')
[[ -n "$placed" ]] || fail "no object is aligned in $SCENE"
$VK stats "$SCENE/labels/bop" --json >"$OUT/stats.json"
for name in $placed; do
  visible=$(python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
print(sum(o["instances"] for o in j["objects"] if o["name"] == sys.argv[2]))' "$OUT/stats.json" "$name")
  ((visible > 0)) || fail "$name is aligned but has no visible label in $SCENE/labels/bop ($OUT/stats.json)"
  echo "labels: $name visible in $visible frames"
done

echo "demo done in $((SECONDS - start)) s:"
echo "  dataset:  $SCENE/labels/ (labelfusion/, bop/, coco/instances.json)"
echo "  montage:  $OUT/montage.png (labels over the colour images; 7-Scenes colour is not registered to depth)"

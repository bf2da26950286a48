#!/usr/bin/env bash
# The main job on the bundled sample data ($VKLABEL_DATA, default ../shared/data): describe every
# RGB-D log and score a trajectory against ground truth. Outputs land in build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${VKLABEL_DATA:-../shared/data}"
VK=build/bin/vklabel
OUT=build/demo
mkdir -p "$OUT"
$VK devices
for log in 7scenes-redkitchen-seq01 open3d-rgbd; do
  echo "== vklabel info $DATA/$log"
  $VK info "$DATA/$log"
done
echo "== vklabel eval ate (TUM fr1/xyz, RGB-D SLAM estimate)"
$VK eval ate "$DATA/tum-trajectories/freiburg1_xyz-groundtruth.txt" \
  "$DATA/tum-trajectories/freiburg1_xyz-rgbdslam.txt" --plot "$OUT/fr1_xyz_ate.png"
echo "== vklabel eval rpe"
$VK eval rpe "$DATA/tum-trajectories/freiburg1_xyz-groundtruth.txt" \
  "$DATA/tum-trajectories/freiburg1_xyz-rgbdslam.txt" --delta 1 --delta-unit s
echo "== vklabel convert (first 30 7-Scenes frames to ElasticFusion .klg)"
$VK convert "$DATA/7scenes-redkitchen-seq01" "$OUT/redkitchen30.klg" --frames 30
$VK info "$OUT/redkitchen30.klg"
echo "== vklabel bench kernels (640x480)"
$VK bench kernels --repeats 10
echo "demo outputs in $OUT/"

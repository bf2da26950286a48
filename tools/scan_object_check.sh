#!/usr/bin/env bash
# A scanned object end to end (issue #24), larger than CI's run of the same test
# (tests/mesh/scan_object_test.cpp): `vklabel synth` orbits the objects on a table (360 degrees,
# noise on), `fuse` tracks it, `mesh` + `mesh --object` cut each object out into a library, and
# each cut-out is compared with its true mesh (symmetric Chamfer mean, bar 2 mm); then another
# synthetic scene is fused, each object placed by `align 1click` with its scanned mesh, rendered,
# and its labels scored against the ground truth (IoU, bar 0.95).
#   tools/scan_object_check.sh [OBJECTS [SCAN_FRAMES [WIDTH [MESH_OPTIONS [REUSE_FRAMES]]]]]
# (default: two boxes, a can, the mustard bottle and the mug, comma-separated, on the orbit
# docs/benchmarks.md tracks; 400 frames at 640x480; mesh "--voxel 0.004"; 8 frames of the other
# scene, always 640x480)
# Needs a build with tests (tools/build.sh) and ../shared/data/ycb-models; the device is
# $VKLABEL_TEST_DEVICE (default llvmpipe). Prints Chamfer and IoU per object; exits 1 when a bar
# is missed.
set -euo pipefail
cd "$(dirname "$0")/.."
export VKLABEL_SCAN_OBJECTS="${1:-003_cracker_box,004_sugar_box,005_tomato_soup_can,006_mustard_bottle,025_mug}"
export VKLABEL_SCAN_FRAMES="${2:-400}" VKLABEL_SCAN_WIDTH="${3:-640}" VKLABEL_SCAN_MESH="${4:---voxel 0.004}"
export VKLABEL_REUSE_FRAMES="${5:-8}"
export VKLABEL_TEST_DEVICE="${VKLABEL_TEST_DEVICE:-llvmpipe}"
build/tests/mesh/vklabel_mesh_scan_tests --gtest_filter='ScanObject.*' || exit 1

#!/usr/bin/env bash
# The end-to-end labelling check at 640x480 on a longer synthetic recording than CI's: synth,
# fuse, table + 3 pixel clicks per object, render, label IoU against the generator's ground truth
# (tests/align/e2e_synth_test.cpp, which CI runs with 8 frames over 30 degrees and five objects).
#   tools/e2e_synth.sh [FRAMES [ORBIT_DEGREES [OBJECTS]]]
# (default 48 frames over 90 degrees; OBJECTS comma-separated, default CI's five and the scissors)
# Needs a build with tests (tools/build.sh) and ../shared/data/ycb-models; the device is
# $VKLABEL_TEST_DEVICE (default llvmpipe). Prints IoU, precision, recall and ADD per object.
# $VKLABEL_E2E_SEED (layout, default 4), $VKLABEL_E2E_FUSE_ARGS and $VKLABEL_E2E_ALIGN_ARGS (more
# options of fuse and of each align 3point) pass through; tools/e2e_diagnose.py reads its output.
set -euo pipefail
cd "$(dirname "$0")/.."
export VKLABEL_E2E_FRAMES="${1:-48}" VKLABEL_E2E_ORBIT_DEG="${2:-90}"
export VKLABEL_E2E_OBJECTS="${3:-011_banana,037_scissors,003_cracker_box,025_mug,005_tomato_soup_can,006_mustard_bottle}"
export VKLABEL_TEST_DEVICE="${VKLABEL_TEST_DEVICE:-llvmpipe}"
exec build/tests/align/vklabel_align_e2e_tests --gtest_filter='EndToEnd.*'

#!/bin/sh
# Records 1000 frames (or $VKLABEL_RECORD_CHECK_FRAMES) from the virtual OpenNI2 sensor, streaming
# 7-Scenes at 30 Hz, to a .klg and checks that the recording equals its source: every frame,
# depth bit-identical, the device's timestamps (docs/capture.md); then `vklabel scan` of the same
# sensor for 35 s (over 1000 frames, fusing at --downsample 4 on the test device) and the same
# check of the scene's log.klg, which holds every frame, skipped ones too. About two minutes.
# Usage: tools/record_check.sh [BUILD_DIR]   (default: build; needs the test targets built)
set -eu
build=${1:-build}
exec "$build/tests/capture/vklabel_capture_openni2_tests" --gtest_also_run_disabled_tests \
  --gtest_filter='VirtualSensor.DISABLED_Records1000FramesEqualToTheSource:VirtualSensor.DISABLED_ScanRecords1000FramesEqualToTheSource'

#!/bin/sh
# Records 1000 frames (or $VKLABEL_RECORD_CHECK_FRAMES) from the virtual OpenNI2 sensor, streaming
# 7-Scenes at 30 Hz, to a .klg and checks that the recording equals its source: every frame,
# depth bit-identical, the device's timestamps (docs/capture.md). About a minute.
# Usage: tools/record_check.sh [BUILD_DIR]   (default: build; needs the test targets built)
set -eu
build=${1:-build}
exec "$build/tests/capture/vklabel_capture_openni2_tests" --gtest_also_run_disabled_tests \
  --gtest_filter='VirtualSensor.DISABLED_Records1000FramesEqualToTheSource'

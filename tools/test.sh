#!/usr/bin/env bash
# The test command (README, .ci/run): installs missing packages, builds, runs every test on
# lavapipe with the Vulkan validation layer, runs the CPU paths' tests again under ASan + UBSan
# (tools/sanitize.sh), then fuzzes every file reader for 30 s under ASan + UBSan (tools/fuzz.sh,
# docs/reliability.md). Real data comes from $VKLABEL_DATA
# (default ../shared/data next to the checkout).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh --if-missing
tools/build.sh
export VKLABEL_TEST_DEVICE="${VKLABEL_TEST_DEVICE:-llvmpipe}"
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900
tools/sanitize.sh
tools/fuzz.sh 30

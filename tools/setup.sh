#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install the packages, build, run the main job on
# the sample data (tools/demo.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
tools/demo.sh

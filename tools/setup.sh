#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install the packages, build, run the main job on
# the sample data (tools/demo.sh: a real 7-Scenes log to labels in LabelFusion, BOP and COCO).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
tools/demo.sh

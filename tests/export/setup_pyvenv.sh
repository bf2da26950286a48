#!/usr/bin/env bash
# Usage: setup_pyvenv.sh PYTHON VENV. Creates VENV with pycocotools, numpy and Pillow (PyPI) for
# tests/export/check_coco.py; when VENV already imports them it returns at once.
set -euo pipefail
python=$1
venv=$2
if [[ -x "$venv/bin/python" ]] && "$venv/bin/python" -c "import pycocotools, numpy, PIL" 2>/dev/null; then
  exit 0
fi
if ! "$python" -m venv --clear "$venv"; then
  echo "setup_pyvenv: '$python -m venv' failed; install the Debian package python3-venv (tools/install-deps.sh)" >&2
  exit 1
fi
"$venv/bin/python" -m pip install --disable-pip-version-check --quiet pycocotools numpy pillow
"$venv/bin/python" -c "import pycocotools, numpy, PIL"

#!/usr/bin/env bash
# Creates or updates fonav's Python environment in .venv (PyTorch for training, onnxruntime
# whose shared library the Rust predictor loads). Idempotent: it reinstalls only when
# tools/train/requirements.txt changed since the last successful install.
set -euo pipefail
cd "$(dirname "$0")/.."
req=tools/train/requirements.txt
stamp=.venv/.fonav-requirements
if [[ -f $stamp ]] && cmp -s "$req" "$stamp"; then
    exit 0
fi
echo "python-env: installing $req into .venv (first run: ~1-2 min)" >&2
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet -r "$req"
cp "$req" "$stamp"

#!/usr/bin/env bash
# Every test of fonav, from a fresh clone (CI runs exactly this via .ci/run): formatting, lints,
# the docs (rustdoc warnings are errors), the Python training package's tests, a smoke training
# run whose model the Rust tests load, the MCAP recording's and the ROS 2 interop tests, then the
# whole workspace's tests, sharing one target directory.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/python-env.sh
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
(cd tools/train && ../../.venv/bin/python -m pytest -q tests)

# Smoke run: a few training steps of a distilled student on a tiny crossroad dataset, exported
# like a real model.
smoke=target/fonav-smoke
cargo run -q -p fonav -- dataset --scene crossroad --trajectories 6 --seed 1 --out "$smoke/data"
PYTHONPATH=tools/train .venv/bin/python -m fonav_train.train --dataset "$smoke/data" --loss enll \
    --out "$smoke/enll" --samples 40 --validation 0 --epochs 1 --max-steps 3 --seed 1 \
    --width 8 --teacher services/predictor/models/crossroad-enll.onnx \
    2>&1 | grep -v -e '^W[0-9]' -e 'torch.onnx'
rm -f "$smoke/enll.ckpt"
# With the debug fonav the smoke run built: the MCAP recording of one short episode, read back
# with the PyPI reader; the ROS 2 bridge in closed loop with Eclipse Cyclone DDS playing the robot.
FONAV_BIN="$(realpath "${CARGO_TARGET_DIR:-target}")/debug/fonav" .venv/bin/python -m pytest -q \
    tools/fonav/tests/test_mcap.py tools/fonav/tests/test_ros2.py
FONAV_SMOKE_MODEL="$PWD/$smoke/enll.onnx" cargo test --workspace

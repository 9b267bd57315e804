#!/usr/bin/env bash
# The warehouse demo, from a fresh clone: sets up the Python environment (its onnxruntime
# library runs the learned predictor), builds fonav (release) and runs the whole pipeline —
# world, predictor, grouper and one MPC per robot as separate processes over iceoryx2 shared
# memory — on the embedded default scenario (warehouse S2) in real time. At the end it prints the
# metrics and the latency report and writes the GIF. Extra arguments go to `fonav run`
# (e.g. `--scenario long-term --duration 10m`). Idempotent: re-running only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/python-env.sh
cargo build --release -p fonav
mkdir -p runs
./target/release/fonav run "$@"

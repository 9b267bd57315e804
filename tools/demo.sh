#!/usr/bin/env bash
# The warehouse demo, from a fresh clone: sets up the Python environment (its onnxruntime
# library runs the learned predictor), builds fonav (release) and runs it on the embedded
# default scenario (S2). Idempotent: re-running only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/python-env.sh
cargo build --release -p fonav
mkdir -p runs
# The paper's method (MPC + energy-based predictor, ENLL), then fonav's MPC with nCVM, then the
# paper's stop-and-wait baseline.
./target/release/fonav eval --scenario s2 --controller mpc --predictor enll --runs 100 --seed 1
./target/release/fonav eval --scenario s2 --controller mpc --predictor ncvm --runs 100 --seed 1
./target/release/fonav eval --scenario s2 --controller rpp --runs 100 --seed 1
./target/release/fonav render --scenario s2 --controller mpc --predictor enll --seed 1 --out runs/s2-mpc-enll.gif
echo "demo: GIF at runs/s2-mpc-enll.gif"

#!/usr/bin/env bash
# The warehouse demo, from a fresh clone: builds fonav (release) and runs it on the embedded
# default scenario (S2). Idempotent: re-running only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p fonav
mkdir -p runs
# fonav's MPC with nCVM predictions grouped by CGF, then the paper's stop-and-wait baseline.
./target/release/fonav eval --scenario s2 --controller mpc --predictor ncvm --runs 100 --seed 1
./target/release/fonav eval --scenario s2 --controller rpp --runs 100 --seed 1
./target/release/fonav render --scenario s2 --controller mpc --predictor ncvm --seed 1 --out runs/s2-mpc-ncvm.gif
echo "demo: GIF at runs/s2-mpc-ncvm.gif"

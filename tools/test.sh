#!/usr/bin/env bash
# Every test of fonav, from a fresh clone (CI runs exactly this via .ci/run): formatting, lints,
# then the whole workspace's tests, sharing one target directory.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace

#!/usr/bin/env bash
# The whole test suite, from a fresh clone: set-up, one shared build, then every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# cdylib plugins are only produced by `cargo build` (BUILD_NOTES gotcha 4); the workspace
# tests load them through dlopen from target/debug.
cargo build --workspace --all-targets
cargo test --workspace --no-fail-fast

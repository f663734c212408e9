#!/usr/bin/env bash
# The whole test suite, from a fresh clone: set-up, one shared build, then every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# cdylib plugins are only produced by `cargo build` (BUILD_NOTES gotcha 4); the workspace
# tests load them through dlopen from target/debug.
cargo build --workspace --all-targets
# The demo's build (scripts/demo.sh: the host without its default features) must keep
# compiling; `check` leaves target/debug's binaries alone.
cargo check -q -p eventlab-host --no-default-features --all-targets
cargo test --workspace --no-fail-fast

#!/usr/bin/env bash
# The demo: a full offline run on the built-in synthetic dataset (frames, ground truth,
# a native method, metrics), from a fresh clone including the build.
#
# The build is the `demo` profile without the host's default features: no downloads,
# git, report writer or foreign-format readers (none is needed offline on generated
# data), dependencies at opt-level 1 and the numeric crates at 3 (Cargo.toml says why).
# `cargo build --release -p eventlab-host` gives the full binary.
set -euo pipefail
cd "$(dirname "$0")/.."
# The demo needs only the build dependencies, not the test fixtures.
EVENTLAB_SKIP_BROWSER=1 EVENTLAB_SKIP_PYTHON=1 EVENTLAB_SKIP_SLURM=1 bash scripts/setup.sh
cargo build --profile demo --no-default-features -q \
    -p eventlab-host -p eventlab-dataset-synthetic -p eventlab-baseline-sparse-event
target_dir="${CARGO_TARGET_DIR:-target}"
"$target_dir/demo/eventlab" run sparse_event synthetic day day2 --set ground_truth_tolerance=25 "$@"

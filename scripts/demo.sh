#!/usr/bin/env bash
# The demo: a full offline run on the built-in synthetic dataset (frames, ground truth,
# a native method, metrics), from a fresh clone including the build.
set -euo pipefail
cd "$(dirname "$0")/.."
# The demo needs only the build dependencies, not the test fixtures.
EVENTLAB_SKIP_BROWSER=1 EVENTLAB_SKIP_PYTHON=1 EVENTLAB_SKIP_SLURM=1 bash scripts/setup.sh
cargo build --release -q -p eventlab-host -p eventlab-dataset-synthetic -p eventlab-baseline-sparse-event
./target/release/eventlab run sparse_event synthetic day day2 --set ground_truth_tolerance=25 "$@"

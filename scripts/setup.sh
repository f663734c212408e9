#!/usr/bin/env bash
# Installs what eventlab's build and tests need on a fresh Debian machine, and nothing
# that is already there. Safe to run repeatedly. As root it uses apt-get directly;
# otherwise it uses sudo when available, and says what is missing when not.
set -euo pipefail

need_apt=()
command -v pkg-config >/dev/null 2>&1 || need_apt+=(pkg-config)
pkg-config --exists hdf5 2>/dev/null || dpkg -s libhdf5-dev >/dev/null 2>&1 || need_apt+=(libhdf5-dev)
# Headless browser for the report page test (skipped with a note when absent).
if [ "${EVENTLAB_SKIP_BROWSER:-0}" != "1" ]; then
  command -v chromium >/dev/null 2>&1 || need_apt+=(chromium)
fi

if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing ${need_apt[*]}" >&2
  SUDO=""
  if [ "$(id -u)" != "0" ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
      echo "setup: please install: ${need_apt[*]} (apt-get install ${need_apt[*]})" >&2; exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq >/dev/null
  $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}" >/dev/null
fi

# Python fixtures used by cross-check tests when importable (numpy reference metrics and
# frames, rosbags for the bag writer). Tests skip with a printed note when they are absent.
if command -v python3 >/dev/null 2>&1 && [ "${EVENTLAB_SKIP_PYTHON:-0}" != "1" ]; then
  if ! python3 -c "import numpy, h5py, rosbags" >/dev/null 2>&1; then
    echo "setup: installing python test fixtures (numpy h5py rosbags)" >&2
    python3 -m pip install -q numpy h5py rosbags >/dev/null 2>&1 || echo "setup: pip install failed; python cross-checks will be skipped" >&2
  fi
fi

# A single-node Slurm for the Slurm executor's real job-array test (about 25 s the first time,
# instant when already running). Only as root; the test prints SKIP when Slurm is absent.
if [ "$(id -u)" = "0" ] && [ "${EVENTLAB_SKIP_SLURM:-0}" != "1" ]; then
  bash "$(dirname "$0")/slurm-local.sh" || echo "setup: single-node Slurm did not start; the Slurm test will be skipped" >&2
fi

#!/usr/bin/env bash
# Installs dependencies, builds, and runs the daemon on the default (simulated) configuration.
# Extra arguments go to robotd, e.g. scripts/run.sh --log-level debug
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh release
exec build/release/daemon/robotd --config config/robotd.toml "$@"

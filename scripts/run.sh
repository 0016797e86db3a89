#!/usr/bin/env bash
# Installs dependencies, builds, and runs the daemon on the default (simulated) configuration, with
# a topological map of the default world ready: on first start (no map in the data directory)
# robotd-build-map maps the world's named spots, about a minute, so that `robotctl goto kitchen
# --wait` works at once from a second terminal.
# Extra arguments go to robotd, e.g. scripts/run.sh --log-level debug
# ROBOTD_DATA_DIR overrides the data directory (default: robotd's own, $XDG_STATE_HOME/robotd or
# ~/.local/state/robotd).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh release
data_dir="${ROBOTD_DATA_DIR:-${XDG_STATE_HOME:-$HOME/.local/state}/robotd}"
mkdir -p "$data_dir"
if [[ ! -e "$data_dir/map.rbtmap" ]]; then
  echo "run.sh: no map in $data_dir yet: mapping the default world's spots (about a minute)"
  build/release/tools/build_sim_map/robotd-build-map --world config/worlds/multi_room.toml \
    --map "$data_dir/map.rbtmap" --png "$data_dir/map.png"
fi
exec build/release/daemon/robotd --config config/robotd.toml --data-dir "$data_dir" "$@"

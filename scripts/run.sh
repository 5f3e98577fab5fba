#!/usr/bin/env bash
# The main job on the default config: set up, then create every stage of configs/base.yaml and
# print the loaded pipeline. (The simulator issue turns this into dataset + eval.)
#   usage: scripts/run.sh [CONFIG] [key.path=value ...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh release
config=${1:-configs/base.yaml}
shift || true
./build/release/bin/qnav pipeline "$config" "$@"

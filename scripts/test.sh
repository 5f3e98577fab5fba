#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the whole test suite.
#   usage: scripts/test.sh [PRESET] [ctest args...]   e.g. scripts/test.sh release -L fast
set -euo pipefail
cd "$(dirname "$0")/.."
preset=release
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then preset=$1; shift; fi
bash scripts/setup.sh "$preset"
ctest --preset "$preset" --output-on-failure --parallel 2 "$@"

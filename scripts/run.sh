#!/usr/bin/env bash
# The main job: set up, generate the default test episodes if they are missing (10 per
# difficulty in the furnished-apartment simulator), evaluate the default config on them, and
# print the summary table and where the pictures are.
#   usage: scripts/run.sh [CONFIG] [key.path=value ...]      (default CONFIG: configs/default.yaml)
set -euo pipefail
here=$(pwd)
cd "$(dirname "$0")/.."
root=$(pwd)
config=configs/default.yaml
if [ $# -gt 0 ] && [ "${1#*=}" = "$1" ]; then
  config=$1
  shift
  case "$config" in /*) ;; *) [ -f "$here/$config" ] && config="$here/$config" ;; esac
fi
bash scripts/setup.sh release
qnav="$root/build/release/bin/qnav"
"$qnav" dataset "$config" "$@"
out="results/$(basename "${config%.yaml}")"
"$qnav" eval "$config" --out "$out" "$@"

#!/usr/bin/env bash
# Installs the Debian packages qnav needs (only the missing ones; silent when all are there),
# then configures and builds a CMake preset (default: release) with ccache.
#   usage: scripts/setup.sh [PRESET]      PRESET: release | debug | asan
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}

packages=(
  cmake ninja-build g++ pkg-config ccache
  libeigen3-dev liboctomap-dev libopencv-dev libyaml-cpp-dev libceres-dev libpcl-dev
  libtorch-dev libbenchmark-dev libgtest-dev libembree-dev libassimp-dev
  nlohmann-json3-dev libzip-dev sweethome3d-furniture sweethome3d wordnet-base
  parallel  # GNU parallel: shards of qnav eval (docs/evaluation_at_scale.md, tests/sim/eval_scale_test.cpp)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

bash scripts/models.sh  # pretrained models (CenterNet) into models/, checked by sha256

# Configure (quietly; the log stays in build/), then build what changed.
mkdir -p build
cmake --preset "$preset" >"build/configure-$preset.log" 2>&1 || { cat "build/configure-$preset.log"; exit 1; }
cmake --build --preset "$preset"

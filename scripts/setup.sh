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

# Configure once; later runs only rebuild what changed.
if [ ! -f "build/$preset/build.ninja" ]; then
  cmake --preset "$preset" >"build-$preset-configure.log" 2>&1 || { cat "build-$preset-configure.log"; exit 1; }
  mkdir -p "build/$preset" && mv "build-$preset-configure.log" "build/$preset/configure.log"
fi
cmake --build --preset "$preset"

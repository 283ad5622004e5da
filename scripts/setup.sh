#!/usr/bin/env bash
# Installs the Debian packages pelt needs to build, test and run (Debian 12). Idempotent and
# non-interactive; uses sudo when not run as root.
set -euo pipefail
packages=(
  build-essential cmake pkg-config ccache
  libglm-dev libstb-dev libopenexr-dev libimath-dev libzip-dev nlohmann-json3-dev libcli11-dev libtbb-dev
  zlib1g-dev libassimp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libegl-dev libopengl-dev libepoxy-dev libegl-mesa0 libgl1-mesa-dri libglfw3-dev libimgui-dev xvfb xauth
  clang libclang-rt-14-dev universal-ctags
  pybind11-dev python3-dev python3-numpy
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages are installed"
fi

#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a picture: installs the packages, builds pelt
# (CMake, Release) and renders the bundled default scene (the furry bunny) to pelt.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_TESTS=OFF -DPELT_BUILD_BENCH=OFF
cmake --build build -j"$(nproc)" --target pelt
./build/pelt render -o pelt.png

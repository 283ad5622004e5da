#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a tested build: installs the packages, builds
# pelt (Release) with its tests, and runs the whole CTest suite. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a tested build: installs the packages, builds
# pelt (Release) with its tests and runs the whole CTest suite; then builds the suite again with
# AddressSanitizer + UndefinedBehaviorSanitizer (gcc, build-asan/) and runs it, and runs every
# libFuzzer target for FUZZ_SECONDS (default here 20) each (scripts/fuzz.sh, clang, build-fuzz/).
# Exits non-zero on any failure. PELT_TEST_SANITIZE=0 stops after the Release suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs="$(nproc)"
t0=$SECONDS
stage() { echo "== test.sh: $1 ($((SECONDS - t0)) s so far)"; }

stage "Release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

if [ "${PELT_TEST_SANITIZE:-1}" != "0" ]; then
  stage "AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
  # -O1: quick to build, still fast enough to run; no benchmarks; the OpenGL backend is tested by
  # the Release suite (its drivers are not built with the sanitizers).
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DPELT_SANITIZE=ON -DPELT_BUILD_BENCH=OFF -DPELT_BUILD_GL=OFF
  cmake --build build-asan -j"$jobs"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir build-asan --output-on-failure -j"$jobs"

  stage "fuzzing"
  FUZZ_SECONDS="${FUZZ_SECONDS:-20}" bash scripts/fuzz.sh
fi
stage "done"

#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a tested build (the README's second command, and
# exactly what .ci/run calls):
#   1. installs the packages (scripts/setup.sh), and checks that no function outside the tests
#      is over 80 lines (scripts/long_functions.sh, CONTRIBUTING.md);
#   2. runs the README's first command, scripts/render.sh, and checks the picture it wrote: every
#      run therefore proves that the two commands work one after the other on the same build/,
#      whatever that left there (render.sh configures build/ without tests or benchmarks);
#   3. configures build/ with every option the suite needs forced on (tests, benchmarks, the GL
#      backend and the Python module required, warnings as errors: the Release build must be
#      warning-free), builds, and runs CTest with --no-tests=error (which includes the install
#      test and the Python module's tests);
#   4. builds the suite with AddressSanitizer + UndefinedBehaviorSanitizer (gcc, build-asan/) and
#      runs it;
#   5. runs every libFuzzer target for FUZZ_SECONDS (default here 20) each (scripts/fuzz.sh).
# A stage that ran fewer tests than the floor in tests/test_floor.txt, or a fuzz target that ran no
# input, fails the run: a test command must not pass by running nothing.
# PELT_TEST_SANITIZE=0 stops after the Release suite (for quick local runs; CI never sets it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs="$(nproc)"
t0=$SECONDS
stage() { echo "== test.sh: $1 ($((SECONDS - t0)) s so far)"; }
fail() {
  echo "test.sh: FAILED: $*" >&2
  exit 1
}

# floor NAME: the least number of tests stage NAME must run (tests/test_floor.txt, "NAME COUNT").
floor() {
  local n
  n="$(awk -v k="$1" '$1 == k { print $2 }' tests/test_floor.txt)"
  [ -n "$n" ] || fail "tests/test_floor.txt has no floor for '$1'"
  echo "$n"
}

# run_ctest NAME DIR: runs the suite in DIR and checks it ran at least the floor for NAME.
run_ctest() {
  local name=$1 dir=$2 log ran
  log="$(mktemp)"
  # pipefail makes a failing ctest fail the pipeline; tee keeps the output on the terminal.
  ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" 2>&1 | tee "$log" ||
    { rm -f "$log"; fail "$name suite failed"; }
  ran="$(sed -n 's/.*tests passed, [0-9]* tests failed out of \([0-9]*\).*/\1/p' "$log" | tail -1)"
  rm -f "$log"
  [ -n "$ran" ] || fail "$name suite: could not read how many tests ran"
  local min
  min="$(floor "$name")"
  [ "$ran" -ge "$min" ] || fail "$name suite ran $ran tests, fewer than the floor of $min in tests/test_floor.txt"
  echo "test.sh: $name suite ran $ran tests (floor $min)"
}

stage "function size (scripts/long_functions.sh: none over 80 lines, CONTRIBUTING.md)"
bash scripts/long_functions.sh 80 || fail "functions over 80 lines (split them into named stages)"

stage "README command 1 (scripts/render.sh) on the same build/"
rm -f pelt.png
bash scripts/render.sh
[ "$(head -c 8 pelt.png | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] ||
  fail "scripts/render.sh did not write a PNG to pelt.png"

stage "Release build and tests"
# Every option is given, not inherited: render.sh (or anything else) may have left build/ with the
# tests, benchmarks or GL backend switched off.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_TESTS=ON -DPELT_BUILD_BENCH=ON \
  -DPELT_BUILD_GL=ON -DPELT_REQUIRE_GL=ON -DPELT_BUILD_PYTHON=ON -DPELT_REQUIRE_PYTHON=ON -DPELT_REQUIRE_ASSIMP=ON \
  -DPELT_WERROR=ON -DPELT_SANITIZE=OFF -DPELT_FUZZ=OFF
cmake --build build -j"$jobs"
run_ctest release build

if [ "${PELT_TEST_SANITIZE:-1}" != "0" ]; then
  stage "AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
  # -O1: quick to build, still fast enough to run; no benchmarks; the OpenGL backend is tested by
  # the Release suite (its drivers are not built with the sanitizers), and so is the Python module
  # (an instrumented module cannot load into Debian's uninstrumented python3).
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DPELT_SANITIZE=ON -DPELT_BUILD_TESTS=ON -DPELT_BUILD_BENCH=OFF \
    -DPELT_BUILD_GL=OFF -DPELT_REQUIRE_GL=OFF -DPELT_BUILD_PYTHON=OFF -DPELT_REQUIRE_PYTHON=OFF \
    -DPELT_FUZZ=OFF -DPELT_WERROR=OFF
  cmake --build build-asan -j"$jobs"
  (
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    run_ctest asan build-asan
  )

  stage "fuzzing"
  FUZZ_SECONDS="${FUZZ_SECONDS:-20}" bash scripts/fuzz.sh
fi
stage "done"

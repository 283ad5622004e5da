#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/fuzz_*.cpp) with clang, -fsanitize=fuzzer,address,undefined,
# in build-fuzz/, and runs each one for FUZZ_SECONDS seconds (default 60) from its committed seed
# corpus fuzz/corpus/<name>/. Fails on any crash, sanitizer report, leak, uncaught exception,
# timeout (10 s on one input) or out-of-memory. A failing input is left in
# build-fuzz/findings/<name>/ (make it a regression test in tests/bad_inputs/); the inputs the
# run discovered collect in build-fuzz/corpus/<name>/, never in the repository.
#
#   scripts/fuzz.sh [NAME...]     e.g. scripts/fuzz.sh obj ply   (default: every target)
#   FUZZ_SECONDS=30 FUZZ_JOBS=2 scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-60}"
jobs="${FUZZ_JOBS:-$(nproc)}"
build=build-fuzz

names=("$@")
if [ "${#names[@]}" -eq 0 ]; then
  for f in fuzz/fuzz_*.cpp; do
    n="$(basename "$f" .cpp)"
    names+=("${n#fuzz_}")
  done
fi

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DPELT_FUZZ=ON -DPELT_SANITIZE=ON -DPELT_BUILD_TESTS=OFF -DPELT_BUILD_BENCH=OFF -DPELT_BUILD_GL=OFF \
  -DPELT_WERROR=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${names[@]/#/pelt_fuzz_}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

run_one() {
  local name="$1"
  local work="$build/corpus/$name" findings="$build/findings/$name" log="$build/logs/$name.log"
  mkdir -p "$work" "$findings" "$build/logs"
  local rc=0
  "$build/fuzz/pelt_fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$work" "fuzz/corpus/$name" >"$log" 2>&1 || rc=$?
  local execs
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $name FAILED (exit $rc) after ${execs:-?} inputs; input in $findings/, log $log:"
    grep -E "ERROR|runtime error|SUMMARY|uncaught|terminate|Test unit written" "$log" | head -20 || true
    return 1
  fi
  # A target that exits 0 without running anything (a broken build, an empty corpus, a wrong flag)
  # must not count as a pass.
  if ! [ "${execs:-0}" -gt 0 ] 2>/dev/null; then
    echo "fuzz: $name FAILED: it ran no inputs (log $log)"
    return 1
  fi
  echo "fuzz: $name ok: ${execs} inputs in ${seconds} s, corpus $(ls "$work" | wc -l) + $(ls "fuzz/corpus/$name" | wc -l) seeds"
  touch "$build/logs/$name.ok"
}

failed=0
running=0
rm -f "$build"/logs/*.ok
for name in "${names[@]}"; do
  [ -d "fuzz/corpus/$name" ] || { echo "fuzz: no seed corpus fuzz/corpus/$name" >&2; exit 1; }
  run_one "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
passed="$(find "$build/logs" -name '*.ok' 2>/dev/null | wc -l)"
if [ "$failed" -eq 0 ] && [ "$passed" -ne "${#names[@]}" ]; then
  echo "fuzz: only $passed of ${#names[@]} targets reported a run" >&2
  failed=1
fi
if [ "$failed" -ne 0 ]; then
  echo "fuzz: FAILED" >&2
  exit 1
fi
echo "fuzz: all ${#names[@]} targets ran ${seconds} s each without a finding"

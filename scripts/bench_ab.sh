#!/usr/bin/env bash
# Compares two pelt binaries (or one binary under two settings) fairly on a machine whose speed
# drifts: the runs alternate A, B, A, B, ... and each prints the median ms per frame and stages.
# Usage: scripts/bench_ab.sh A_BINARY B_BINARY ROUNDS [pelt bench options...]
#   e.g. scripts/bench_ab.sh /tmp/pelt_before build/pelt 3 --frames 20 --threads 2
set -euo pipefail
a=$1 b=$2 rounds=$3
shift 3
for _ in $(seq "$rounds"); do
  for v in A B; do
    bin=$a
    [ "$v" = B ] && bin=$b
    printf '%s ' "$v"
    "$bin" bench --json -q "$@" | python3 -c "import json, sys
d = json.load(sys.stdin)
print(d['ms_per_frame'], {k: round(x, 2) for k, x in d['stages'].items()})"
  done
done

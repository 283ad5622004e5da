#!/usr/bin/env bash
# Runs the benchmark configurations of docs/performance.md and prints one JSON line each.
# Usage: scripts/bench_report.sh [FRAMES]   (needs build/pelt)
set -euo pipefail
cd "$(dirname "$0")/.."
pelt=${PELT:-build/pelt}
frames=${1:-10}
run() { local label=$1; shift; printf '{"config": "%s", "result": %s}\n' "$label" "$("$pelt" bench --frames "$frames" --json -q "$@")"; }
run "paper 10k, 2 threads" --threads 2
run "paper 10k, 1 thread" --threads 1
run "paper 10k, 3 separate threshold passes" --threads 2 --set pattern.single_traversal=false
run "paper 10k, per image" --threads 2 --set composite=per_image --set btf.offset=0
run "100k" --threads 2 --set sampling.count=100000 --set sampling.method=random --set micropolygons.size=0.01265
run "1M" --threads 2 --set sampling.count=1000000 --set sampling.method=random --set micropolygons.size=0.004
for n in 10000 100000 1000000; do
  size=$(python3 -c "print(0.04 * (10230 / $n) ** 0.5)")
  for res in 256 512 1024 2048; do
    run "scaling $n at $res" --threads 2 --width "$res" --height "$res" --set sampling.count=$n \
      --set sampling.method=random --set micropolygons.size="$size"
  done
done

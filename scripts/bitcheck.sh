#!/usr/bin/env bash
# Renders a fixed set of float EXRs and compares them byte for byte with an earlier set, to prove
# that a refactoring changed no pixel. The set: every examples/*.json at its own camera and at two
# orbit angles, the paper's scene (examples/bunny_fur.json) at 1024x1024 with btf.shading_rate
# 1, 2 and 8, and two examples on the GL backend (when the binary has it).
#
# Usage: scripts/bitcheck.sh REF_DIR OUT_DIR [PELT_BINARY]
#   Renders into OUT_DIR with PELT_BINARY (default build/pelt). When REF_DIR is "-" it only
#   renders (make the reference this way, before the change); otherwise it then cmp's every file
#   of REF_DIR against OUT_DIR and exits 1 if any differs or is missing.
#   e.g. scripts/bitcheck.sh - /tmp/ref            # before
#        scripts/bitcheck.sh /tmp/ref /tmp/now     # after each step
set -euo pipefail
ref=$1 out=$2
root=$(cd "$(dirname "$0")/.." && pwd)
pelt=${3:-$root/build/pelt}
mkdir -p "$out"

# Binaries that write metadata (pelt render --metadata) put timings in by default: left out, so
# equal pixels give equal bytes.
meta=()
if "$pelt" render --help 2>&1 | grep -q -- '--metadata'; then meta=(--metadata none); fi

render() {  # NAME ARGS...
  local name=$1
  shift
  "$pelt" render -q "$@" "${meta[@]}" -o "$out/$name.exr"
}

for scene in "$root"/examples/*.json; do
  name=$(basename "$scene" .json)
  render "$name" "$scene" --threads 2
  for az in 55 200; do
    render "${name}_az$az" "$scene" --threads 2 --set camera.azimuth_deg=$az
  done
done
for rate in 1 2 8; do
  render "paper_1024_rate$rate" "$root/examples/bunny_fur.json" --threads 2 --width 1024 --height 1024 \
    --set btf.shading_rate=$rate
done
if "$pelt" render --help 2>&1 | grep -q -- '--backend'; then
  for name in bunny_fur fig8_per_image; do
    render "gl_$name" "$root/examples/$name.json" --backend gl
  done
fi

[ "$ref" = - ] && exit 0
status=0
count=0
for f in "$ref"/*.exr; do
  count=$((count + 1))
  if ! cmp -s "$f" "$out/$(basename "$f")"; then
    echo "differs: $(basename "$f")"
    status=1
  fi
done
echo "bitcheck: $count files compared, $([ $status = 0 ] && echo 'all identical' || echo 'SOME DIFFER')"
exit $status
